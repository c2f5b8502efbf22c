#pragma once
// `gyrocal-archive --verify` (issue 26 item 1): every session's hash chain recomputed from
// PostgreSQL's copy. The copy of each journal is put back, row for row with the types it was
// stored with, into a scratch journal (a temporary SQLite file made by the journal's own
// Journal::open), and the journal's own Journal::verify walks it: the same hash rule, the same
// signed-head checks and the same first-bad-row report as `gyrocal verify`, none of it
// reimplemented here.

#include <cstdint>
#include <optional>
#include <ostream>
#include <pqxx/pqxx>
#include <string>

namespace gyrocal::archive {

struct VerifyOutcome {
    std::int64_t sessions = 0;  // sessions verified
    std::int64_t broken = 0;    // of them, with a bad link (or a copy that is no journal's)
};

// One line a session on `out`: "station S journal J: " and the chain's report
// (ChainReport::describe: "journal chain of session X: N rows, intact…" or
// "readings row 143 (chain 151): altered: …"). `station`: only that station's journals.
VerifyOutcome verify_archive(pqxx::connection& pg, std::ostream& out,
                             const std::optional<std::string>& station = std::nullopt);

}  // namespace gyrocal::archive
