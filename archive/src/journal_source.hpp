#pragma once
// A station's SQLite journal as the archiver reads it (private to archive/): opened with
// SQLITE_OPEN_READONLY (the archiver never writes a journal), reopened when its path names
// another file, and a thin statement wrapper that hands each column to PostgreSQL as its text
// input. Used by the archiver's thread only.

#include <sqlite3.h>
#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gyrocal/archive/archiver.hpp"

namespace gyrocal::archive {

namespace detail {

// A journal that cannot be read now (missing, locked, of another schema): the pass goes on
// with the other journals and this one is tried again at the next.
struct JournalError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct SqliteCloser {
    void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
struct StatementCloser {
    void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};

class Query {
  public:
    Query(sqlite3* db, const std::string& sql);
    Query& text(int i, std::string_view value);
    Query& integer(int i, std::int64_t value);
    bool step();  // true: a row; false: done; throws JournalError
    int columns() const { return sqlite3_column_count(stmt_.get()); }
    bool is_null(int c) const { return sqlite3_column_type(stmt_.get(), c) == SQLITE_NULL; }
    std::int64_t integer_at(int c) const { return sqlite3_column_int64(stmt_.get(), c); }
    std::string text_at(int c) const;
    // The column as PostgreSQL's text input for the column's type: an INTEGER in decimal, a
    // REAL as its shortest round-trip decimal (std::to_chars; float8in reads it back exactly),
    // TEXT as is, a BLOB as bytea's hex form ("\x0a1b"); nullopt for NULL.
    std::optional<std::string> pg_value(int c) const;

  private:
    sqlite3* db_;
    std::unique_ptr<sqlite3_stmt, StatementCloser> stmt_;
};

bool has_table(sqlite3* db, std::string_view name);

}  // namespace detail

struct Archiver::Follower {
    JournalSource source;
    std::unique_ptr<sqlite3, detail::SqliteCloser> db;
    dev_t dev = 0;
    ino_t ino = 0;
    std::int64_t data_version = -1;
    bool immutable = false;         // read as it stands (the daemon stopped, the folder not ours)
    std::int64_t mtime_ns = -1;     // while immutable: the file's mtime at the last pass
    bool dirty = true;              // look at it at the next pass whatever data_version says
    std::string last_problem;       // the last problem logged, so a lasting one is logged once
    std::set<std::string> refused;  // sessions of another station (logged once each)

    // Opens (or reopens) the file when needed; true when it changed since the last pass.
    bool changed();
    void open(bool as_immutable);
    void close() { db.reset(); }
};

}  // namespace gyrocal::archive
