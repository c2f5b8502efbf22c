#include "sqlite.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <utility>

#include "gyrocal/journal/latency_histogram.hpp"
#include "signing.hpp"

namespace gyrocal::journal::detail {

namespace {

const sqlite3_destructor_type kTransient =
    reinterpret_cast<sqlite3_destructor_type>(static_cast<std::intptr_t>(-1));

}  // namespace

void fail(Errc code, std::string message) {
    throw Failure{make_error(code, std::move(message))};
}

std::string prefix(const std::filesystem::path& path) {
    return "journal " + path.string() + ": ";
}

void fail_db(sqlite3* db, const std::filesystem::path& path, std::string_view what) {
    fail(Errc::io, prefix(path) + std::string{what} + ": " + sqlite3_errmsg(db));
}

Statement::Statement(sqlite3* db, const std::filesystem::path& path, std::string_view sql)
    : db_(db), path_(&path) {
    sqlite3_stmt* raw = nullptr;
    if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &raw, nullptr) !=
        SQLITE_OK) {
        fail_db(db, path, "cannot prepare '" + std::string{sql} + "'");
    }
    stmt_.reset(raw);
}

Statement& Statement::text(int i, std::string_view value) {
    check(sqlite3_bind_text(stmt_.get(), i, value.data(), static_cast<int>(value.size()),
                            kTransient));
    return *this;
}

Statement& Statement::integer(int i, std::int64_t value) {
    check(sqlite3_bind_int64(stmt_.get(), i, value));
    return *this;
}

Statement& Statement::real(int i, double value) {
    check(sqlite3_bind_double(stmt_.get(), i, value));
    return *this;
}

Statement& Statement::null(int i) {
    check(sqlite3_bind_null(stmt_.get(), i));
    return *this;
}

Statement& Statement::blob(int i, const std::vector<std::uint8_t>& bytes) {
    // An empty vector's data() may be null, which SQLite would store as NULL.
    check(bytes.empty()
              ? sqlite3_bind_zeroblob(stmt_.get(), i, 0)
              : sqlite3_bind_blob64(stmt_.get(), i, bytes.data(), bytes.size(), kTransient));
    return *this;
}

bool Statement::step() {
    const int rc = sqlite3_step(stmt_.get());
    if (rc == SQLITE_ROW) {
        return true;
    }
    if (rc == SQLITE_DONE) {
        return false;
    }
    fail_db(db_, *path_, std::string{"cannot execute '"} + sqlite3_sql(stmt_.get()) + "'");
}

std::string Statement::column_text(int c) const {
    const auto* p = sqlite3_column_text(stmt_.get(), c);
    const int n = sqlite3_column_bytes(stmt_.get(), c);
    return p == nullptr
               ? std::string{}
               : std::string{reinterpret_cast<const char*>(p), static_cast<std::size_t>(n)};
}

std::vector<std::uint8_t> Statement::column_blob(int c) const {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_.get(), c));
    const int n = sqlite3_column_bytes(stmt_.get(), c);
    return p == nullptr ? std::vector<std::uint8_t>{} : std::vector<std::uint8_t>(p, p + n);
}

ChainValue Statement::column_value(int c) const {
    switch (sqlite3_column_type(stmt_.get(), c)) {
        case SQLITE_INTEGER:
            return {'I', std::to_string(column_integer(c))};
        case SQLITE_FLOAT: {
            std::array<char, 64> buf{};
            const auto end = std::to_chars(buf.data(), buf.data() + buf.size(), column_real(c));
            return {'R', std::string{buf.data(), end.ptr}};
        }
        case SQLITE_TEXT:
            return {'T', column_text(c)};
        case SQLITE_BLOB: {
            const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_.get(), c));
            const int n = sqlite3_column_bytes(stmt_.get(), c);
            return {'B',
                    p == nullptr ? std::string{} : std::string{p, static_cast<std::size_t>(n)}};
        }
        default:
            return {'N', {}};
    }
}

void Statement::check(int rc) {
    if (rc != SQLITE_OK) {
        fail_db(db_, *path_, "cannot bind a parameter");
    }
}

void exec(sqlite3* db, const std::filesystem::path& path, const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
        std::string text = message != nullptr ? message : sqlite3_errmsg(db);
        sqlite3_free(message);
        fail(Errc::io, prefix(path) + "cannot execute '" + sql + "': " + text);
    }
}

int user_version(sqlite3* db, const std::filesystem::path& path) {
    Statement s(db, path, "PRAGMA user_version");
    s.step();
    return static_cast<int>(s.column_integer(0));
}

void check_same_file(const std::filesystem::path& path, const JournalFileId& id) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int e = errno;
        fail(Errc::io,
             prefix(path) +
                 (e == ENOENT
                      ? std::string{"the file was deleted while the daemon had it "
                                    "open; nothing more is written to it (what "
                                    "is written to an unlinked file is lost): "
                                    "restore it, then restart gyrocald (which refuses a new empty "
                                    "journal unless told --new-journal)"}
                      : std::string{"cannot stat: "} + std::strerror(e)));
    }
    if (static_cast<std::uint64_t>(st.st_dev) != id.dev ||
        static_cast<std::uint64_t>(st.st_ino) != id.ino) {
        fail(Errc::io, prefix(path) +
                           "the file was replaced while the daemon had it open (another inode is "
                           "at its path now); nothing more is written: restart gyrocald");
    }
    if (st.st_nlink == 0) {
        fail(Errc::io, prefix(path) + "the file has no links left; nothing more is written");
    }
    if (::access(path.c_str(), W_OK) != 0) {
        fail(Errc::io, prefix(path) + "the file is not writable now (" + std::strerror(errno) +
                           "); nothing more can be recorded");
    }
}

JournalFileId file_id(const std::filesystem::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        fail(Errc::io, prefix(path) + "cannot stat: " + std::strerror(errno));
    }
    return {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}

Transaction::Transaction(sqlite3* db, const std::filesystem::path& path, const JournalFileId* file)
    : db_(db), path_(&path) {
    if (file != nullptr) {
        check_same_file(path, *file);
    }
    begun_ = std::chrono::steady_clock::now();
    exec(db_, *path_, "BEGIN IMMEDIATE");
}

Transaction::~Transaction() {
    if (active_) {
        sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        forget_moved_heads(db_);
    }
}

void Transaction::commit() {
    // Issue 30 item 2: every head this transaction moved is signed inside it, so no head is
    // ever committed without its signature (one Ed25519 signature per moved head).
    sign_moved_heads(db_, *path_);
    exec(db_, *path_, "COMMIT");
    active_ = false;
    commit_latency_histogram().observe(std::chrono::steady_clock::now() - begun_);
}

ReadSnapshot::ReadSnapshot(sqlite3* db, const std::filesystem::path& path) : db_(db) {
    exec(db, path, "BEGIN");
}

ReadSnapshot::~ReadSnapshot() {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
}

}  // namespace gyrocal::journal::detail
