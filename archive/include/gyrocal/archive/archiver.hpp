#pragma once
// The archiver (issue 26 item 1; docs/archive.md): follows stations' journals read-only and
// mirrors every session into PostgreSQL.
//
// At least once, with idempotent writes: each session is copied in one PostgreSQL transaction
// that also moves its high-water mark (sessions.archived_seq, the last link of its chain
// copied, and archived_signature, what the rest of it looked like), so a copy cut anywhere is
// either all there or not at all, and the next pass starts from PostgreSQL's marks. A chained
// row is keyed by (station, journal, session, chain_seq) and written INSERT … ON CONFLICT DO
// NOTHING; a row the journal updates in place (the session, its runs, its results, its draft)
// is written ON CONFLICT DO UPDATE. A reading the journal discards (a run redone after a crash)
// is deleted from the copy by the tombstone that replaces it, in the tombstone's transaction.
//
// Lifecycle: constructed with the configuration; pass() on a connection copies what changed;
// run() loops over pass() every poll_ms until stopped, reconnecting with backoff when the
// database goes. One thread (the program's) calls every member.

#include <spdlog/fwd.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <pqxx/pqxx>
#include <vector>

#include "gyrocal/archive/config.hpp"

namespace gyrocal::archive {

struct PassResult {
    std::int64_t sessions_copied = 0;
    std::int64_t rows_copied = 0;
    bool complete = true;  // false when some journal or session could not be copied this pass
};

class Archiver {
  public:
    Archiver(ArchiveConfig config, std::shared_ptr<spdlog::logger> log);
    ~Archiver();
    Archiver(const Archiver&) = delete;
    Archiver& operator=(const Archiver&) = delete;

    // One pass over every journal whose file changed since the last pass (every one, the first
    // time and after a reconnect). Throws pqxx::broken_connection when the database goes
    // during the pass: what was committed stays.
    PassResult pass(pqxx::connection& db);

    // Follows the journals until `stop`: a pass every poll_ms (SQLite's data_version says which
    // journals changed), reconnecting with backoff (0.2 s doubling to 5 s) when the database
    // cannot be reached, and saying so in the log. once: one complete pass, then return.
    // Returns the exit code: 0, or 1 when `once` could not complete its pass.
    int run(const std::atomic<bool>& stop, bool once);

    // Marks every journal to be looked at again (after a reconnect).
    void mark_all_dirty();

  private:
    struct Follower;
    ArchiveConfig config_;
    std::shared_ptr<spdlog::logger> log_;
    std::vector<std::unique_ptr<Follower>> followers_;
};

}  // namespace gyrocal::archive
