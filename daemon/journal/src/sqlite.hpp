#pragma once
// The journal's thin SQLite layer (private to daemon/journal): prepared statements, plain
// execution, write transactions and read snapshots, each an RAII owner, and the rule that a
// failed call throws Failure inside the library and guard() turns it into the Error value every
// public member returns (STYLE "Errors and ownership": no exception leaves the library).
//
// Every function here is called on the thread that owns the connection (a Journal, like an
// sqlite3*, is used by one thread at a time).

#include <sqlite3.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "gyrocal/api/result.hpp"
#include "gyrocal/journal/journal.hpp"

namespace gyrocal::journal::detail {

// What a failed call throws inside the library; guard() returns its error.
struct Failure {
    Error error;
};

[[noreturn]] void fail(Errc code, std::string message);
// "journal PATH: ", how every message of the journal begins.
std::string prefix(const std::filesystem::path& path);
// Errc::io with `what` and SQLite's own message for the connection's last error.
[[noreturn]] void fail_db(sqlite3* db, const std::filesystem::path& path, std::string_view what);

// Runs `body`, turning a Failure (or bad_alloc) into the Error of its Result.
template <class F>
auto guard(F&& body) -> Result<std::invoke_result_t<F>> {
    using T = std::invoke_result_t<F>;
    try {
        if constexpr (std::is_void_v<T>) {
            body();
            return Result<void>{};
        } else {
            return Result<T>{body()};
        }
    } catch (const Failure& f) {
        return f.error;
    } catch (const std::bad_alloc&) {
        return make_error(Errc::io, "journal: out of memory");
    }
}

struct Finalizer {
    void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};

// A prepared statement (RAII). Parameters and columns are 1-based and 0-based, as in SQLite.
class Statement {
  public:
    Statement(sqlite3* db, const std::filesystem::path& path, std::string_view sql);

    Statement& text(int i, std::string_view value);
    Statement& integer(int i, std::int64_t value);
    Statement& real(int i, double value);
    Statement& null(int i);
    Statement& opt_real(int i, std::optional<double> value) {
        return value ? real(i, *value) : null(i);
    }
    Statement& opt_integer(int i, std::optional<std::int64_t> value) {
        return value ? integer(i, *value) : null(i);
    }
    Statement& opt_text(int i, std::optional<std::string_view> value) {
        return value ? text(i, *value) : null(i);
    }
    Statement& blob(int i, const std::vector<std::uint8_t>& bytes);

    // True while there is a row to read.
    bool step();
    void run() {
        while (step()) {
        }
    }

    bool is_null(int c) const { return sqlite3_column_type(stmt_.get(), c) == SQLITE_NULL; }
    std::string column_text(int c) const;
    std::int64_t column_integer(int c) const { return sqlite3_column_int64(stmt_.get(), c); }
    double column_real(int c) const { return sqlite3_column_double(stmt_.get(), c); }
    std::optional<double> column_opt_real(int c) const {
        return is_null(c) ? std::nullopt : std::optional<double>{column_real(c)};
    }
    std::optional<std::int64_t> column_opt_integer(int c) const {
        return is_null(c) ? std::nullopt : std::optional<std::int64_t>{column_integer(c)};
    }
    std::vector<std::uint8_t> column_blob(int c) const;

    // A column as the chain encodes it (chain_bytes): its storage class and its bytes.
    ChainValue column_value(int c) const;

  private:
    void check(int rc);

    sqlite3* db_;
    const std::filesystem::path* path_;
    std::unique_ptr<sqlite3_stmt, Finalizer> stmt_;
};

// sqlite3_exec of `sql` (one or more statements), throwing on failure.
void exec(sqlite3* db, const std::filesystem::path& path, const char* sql);

// PRAGMA user_version.
int user_version(sqlite3* db, const std::filesystem::path& path);

// Throws unless `path` still names the file `id` (see Journal::check_file).
void check_same_file(const std::filesystem::path& path, const JournalFileId& id);

// (st_dev, st_ino) of the file at `path`, throwing when it cannot be stat'ed.
JournalFileId file_id(const std::filesystem::path& path);

// BEGIN IMMEDIATE … COMMIT; rolled back unless committed. With `file`, checks first that the
// journal's path still names the file it opened. A committed transaction's time, from BEGIN
// IMMEDIATE (so the wait for the write lock counts) to COMMIT's return (synchronous=FULL: the
// WAL synced), goes to commit_latency_histogram(): what a runner waits for before it may move
// on (docs/console.md "Metrics": gyrocal_journal_commit_duration_seconds). A rolled-back one does not.
class Transaction {
  public:
    Transaction(sqlite3* db, const std::filesystem::path& path,
                const JournalFileId* file = nullptr);
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    ~Transaction();
    void commit();

  private:
    sqlite3* db_;
    const std::filesystem::path* path_;
    bool active_ = true;
    std::chrono::steady_clock::time_point begun_;
};

// BEGIN … ROLLBACK around reads: in WAL mode every read inside sees one snapshot, so rows a
// session thread links meanwhile (on its own connection) cannot make a consistent chain look
// broken.
class ReadSnapshot {
  public:
    ReadSnapshot(sqlite3* db, const std::filesystem::path& path);
    ReadSnapshot(const ReadSnapshot&) = delete;
    ReadSnapshot& operator=(const ReadSnapshot&) = delete;
    ~ReadSnapshot();

  private:
    sqlite3* db_;
};

}  // namespace gyrocal::journal::detail
