#pragma once
// Signed chain heads (issue 30 item 2; docs/certificate.md "The records' integrity"), private to
// daemon/journal: every write transaction that moves a session's head (link_row, start_chain)
// notes the session; Transaction::commit signs each noted head, inside the transaction, with the
// process's station key (station_key()) and stores the signature beside it (chain_heads, schema
// 6), with the public key recorded once (station_keys), so verify needs the journal alone. No key
// installed: the head is committed unsigned. Called on the connection's thread.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "gyrocal/journal/station_key.hpp"

namespace gyrocal::journal::detail {

// The head of `session_id` moved in the open transaction of `db`.
void note_head_moved(sqlite3* db, std::string_view session_id);
// Signs the heads noted on `db` (before its COMMIT); a no-op without a key or before schema 6.
void sign_moved_heads(sqlite3* db, const std::filesystem::path& path);
// The transaction of `db` was rolled back: its notes go with it.
void forget_moved_heads(sqlite3* db);

// A signed head as stored, its key's public half as the journal records it.
struct SignedHead {
    std::int64_t seq = 0;
    std::string hash;
    std::string fingerprint;
    std::string signature;
    std::optional<PublicKey> recorded_key;  // nullopt when station_keys has no such key
};
// The session's signed heads by seq; empty before schema 6.
std::map<std::int64_t, SignedHead> signed_heads(sqlite3* db, const std::filesystem::path& path,
                                                std::string_view session_id);

// Checks the signed head `h` against the chain's own hash at its seq (`chain_hash`) and its
// signature, with `trusted` when given, else with the key recorded in the journal. Empty when
// it holds, else what fails, in words.
std::string check_head(std::string_view session_id, const SignedHead& h,
                       std::string_view chain_hash, const std::optional<PublicKey>& trusted);

}  // namespace gyrocal::journal::detail
