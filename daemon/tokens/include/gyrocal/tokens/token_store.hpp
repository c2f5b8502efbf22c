#pragma once
// The web console's bearer tokens (docs/console.md "The web console" > "Tokens"): a token has a
// name, a scope and the operator it acts as; the daemon keeps, in the tokens file, only their
// salted SHA-256 hashes.
//
// A token is "gct_" + 8 lowercase hex digits (its id) + "_" + 43 base64url characters (32
// bytes from RAND_bytes), 56 characters in all. It is shown once, by create(); the store keeps
// a 16-byte random salt and SHA-256(salt || token), and authenticate() compares in constant
// time (CRYPTO_memcmp). A plain hash, not a password KDF, is enough: the token carries 256
// random bits, so there is nothing to guess a dictionary for.
//
// The tokens file (JSON, mode 0600, rewritten whole and atomically on every change):
//
//   {"version": 1,
//    "tokens": [{"id": "1a2b3c4d", "name": "wall display", "scope": "view",
//                "operator": "wall display", "created_at": "2026-01-05T10:00:00Z",
//                "salt": "<32 lowercase hex>", "sha256": "<64 lowercase hex>"}, ...]}
//
// At most kMaxFileBytes and kMaxTokens; ids and names unique; a name printable UTF-8 of 1 to
// kMaxNameBytes bytes, an operator of 1 to kMaxOperatorBytes (api/text.hpp's check);
// unknown and duplicate keys refused; nesting at most kMaxDepth levels.
//
// Thread: not synchronised. gyrocald's Server owns one and calls it on its event loop only;
// the HTTP front calls authenticate() on the same loop.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/api/result.hpp"

namespace gyrocal::tokens {

inline constexpr std::size_t kMaxFileBytes = std::size_t{1} << 20U;  // 1 MiB
inline constexpr std::size_t kMaxTokens = 256;
inline constexpr std::size_t kMaxNameBytes = 64;
inline constexpr std::size_t kMaxOperatorBytes = 256;  // as the control API's names
inline constexpr std::size_t kMaxDepth = 8;            // the format needs 3
inline constexpr std::size_t kTokenChars = 56;         // 4 + 8 + 1 + 43

// What a token may do (docs/console.md "Tokens"): view every GET; control also start, pause,
// resume, abort and confirm as its operator; admin as control (issuing moved to `issue`, issue
// 25); issue every GET and POST issue, as its operator, who must be a signatory of the
// laboratory file (checked by the daemon when the token is made: the store knows no laboratory);
// records only the laboratory's records page (gyrocal-archive serve, issue 26 item 3), never
// the daemon's routes.
enum class Scope { view, control, admin, issue, records };

std::string_view to_string(Scope scope);
// "view", "control", "admin" or "issue"; nothing for any other text.
std::optional<Scope> parse_scope(std::string_view text);
// Whether a token of scope `have` may do what needs `need`.
bool permits(Scope have, Scope need);

// A token as anyone may see it: never its salt, hash or plaintext.
struct TokenRecord {
    std::string id;  // 8 lowercase hex digits, the token's own
    std::string name;
    Scope scope = Scope::view;
    std::string operator_name;  // "operator" in the file and on the wire
    std::string created_at;     // UTC, "2026-01-05T10:00:00Z"
    bool operator==(const TokenRecord&) const = default;
};

class TokenStore {
  public:
    // Reads `file`; an absent file is a store with no tokens yet (created on the first
    // create()). Any other problem (unreadable, not a regular file, over kMaxFileBytes, not
    // JSON, a wrong field) throws InputError naming the file and, where there is one, the field
    // ("tokens[2].salt").
    static TokenStore load(const std::filesystem::path& file);
    // The tokens file's text, as load() would read it from `file` (for tests and the fuzzer).
    static TokenStore parse(std::string_view text, const std::filesystem::path& file);

    // Makes a token and writes the file (mode 0600) before returning the record and the
    // plaintext, which is never kept. An empty `operator_name` is the name. Errors:
    // invalid_argument (a bad name or operator), invalid_state (the name is taken; kMaxTokens
    // already), io (the file cannot be written: nothing changed), fault (no random bytes).
    Result<std::pair<TokenRecord, std::string>> create(std::string name, Scope scope,
                                                       std::string operator_name);
    // Removes the token named `name` and writes the file. Errors: invalid_argument (no token has
    // that name), io (the file cannot be written: the token stays).
    Result<void> revoke(const std::string& name);

    std::vector<TokenRecord> list() const;  // in order of creation
    std::optional<TokenRecord> find(std::string_view name) const;
    // The token `token` is, or nothing: unknown, revoked, or not of a token's form at all.
    std::optional<TokenRecord> authenticate(std::string_view token) const;

    const std::filesystem::path& file() const { return file_; }
    std::size_t size() const { return entries_.size(); }

  private:
    struct Entry {
        TokenRecord record;
        std::string salt;    // 16 bytes
        std::string sha256;  // 32 bytes: SHA-256(salt || token)
    };
    explicit TokenStore(std::filesystem::path file) : file_(std::move(file)) {}
    Result<void> save(const std::vector<Entry>& entries) const;

    std::filesystem::path file_;
    std::vector<Entry> entries_;
};

}  // namespace gyrocal::tokens
