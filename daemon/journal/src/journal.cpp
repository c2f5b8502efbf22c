#include "gyrocal/journal/journal.hpp"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <new>
#include <tuple>
#include <type_traits>
#include <utility>

#include "gyrocal/api/sha256.hpp"

namespace gyrocal::journal {

namespace {

// Inside this file a failed SQLite call throws Failure; every public member catches it and
// returns the Error, so no exception leaves the library.
struct Failure {
    Error error;
};

[[noreturn]] void fail(Errc code, std::string message) {
    throw Failure{make_error(code, std::move(message))};
}

std::string prefix(const std::filesystem::path& path) {
    return "journal " + path.string() + ": ";
}

[[noreturn]] void fail_db(sqlite3* db, const std::filesystem::path& path, std::string_view what) {
    fail(Errc::io, prefix(path) + std::string{what} + ": " + sqlite3_errmsg(db));
}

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

const sqlite3_destructor_type kTransient =
    reinterpret_cast<sqlite3_destructor_type>(static_cast<std::intptr_t>(-1));

struct Finalizer {
    void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};

// A prepared statement (RAII). Parameters and columns are 1-based and 0-based, as in SQLite.
class Statement {
  public:
    Statement(sqlite3* db, const std::filesystem::path& path, std::string_view sql)
        : db_(db), path_(&path) {
        sqlite3_stmt* raw = nullptr;
        if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &raw, nullptr) !=
            SQLITE_OK) {
            fail_db(db, path, "cannot prepare '" + std::string{sql} + "'");
        }
        stmt_.reset(raw);
    }

    Statement& text(int i, std::string_view value) {
        check(sqlite3_bind_text(stmt_.get(), i, value.data(), static_cast<int>(value.size()),
                                kTransient));
        return *this;
    }
    Statement& integer(int i, std::int64_t value) {
        check(sqlite3_bind_int64(stmt_.get(), i, value));
        return *this;
    }
    Statement& real(int i, double value) {
        check(sqlite3_bind_double(stmt_.get(), i, value));
        return *this;
    }
    Statement& null(int i) {
        check(sqlite3_bind_null(stmt_.get(), i));
        return *this;
    }
    Statement& opt_real(int i, std::optional<double> value) {
        return value ? real(i, *value) : null(i);
    }
    Statement& opt_integer(int i, std::optional<std::int64_t> value) {
        return value ? integer(i, *value) : null(i);
    }
    Statement& opt_text(int i, std::optional<std::string_view> value) {
        return value ? text(i, *value) : null(i);
    }
    Statement& blob(int i, const std::vector<std::uint8_t>& bytes) {
        // An empty vector's data() may be null, which SQLite would store as NULL.
        check(bytes.empty()
                  ? sqlite3_bind_zeroblob(stmt_.get(), i, 0)
                  : sqlite3_bind_blob64(stmt_.get(), i, bytes.data(), bytes.size(), kTransient));
        return *this;
    }

    // True while there is a row to read.
    bool step() {
        const int rc = sqlite3_step(stmt_.get());
        if (rc == SQLITE_ROW) {
            return true;
        }
        if (rc == SQLITE_DONE) {
            return false;
        }
        fail_db(db_, *path_, std::string{"cannot execute '"} + sqlite3_sql(stmt_.get()) + "'");
    }
    void run() {
        while (step()) {
        }
    }

    bool is_null(int c) const { return sqlite3_column_type(stmt_.get(), c) == SQLITE_NULL; }
    std::string column_text(int c) const {
        const auto* p = sqlite3_column_text(stmt_.get(), c);
        const int n = sqlite3_column_bytes(stmt_.get(), c);
        return p == nullptr
                   ? std::string{}
                   : std::string{reinterpret_cast<const char*>(p), static_cast<std::size_t>(n)};
    }
    std::int64_t column_integer(int c) const { return sqlite3_column_int64(stmt_.get(), c); }
    double column_real(int c) const { return sqlite3_column_double(stmt_.get(), c); }
    std::optional<double> column_opt_real(int c) const {
        return is_null(c) ? std::nullopt : std::optional<double>{column_real(c)};
    }
    std::optional<std::int64_t> column_opt_integer(int c) const {
        return is_null(c) ? std::nullopt : std::optional<std::int64_t>{column_integer(c)};
    }
    std::vector<std::uint8_t> column_blob(int c) const {
        const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_.get(), c));
        const int n = sqlite3_column_bytes(stmt_.get(), c);
        return p == nullptr ? std::vector<std::uint8_t>{} : std::vector<std::uint8_t>(p, p + n);
    }

    // A column as the chain encodes it (chain_bytes): its storage class and its bytes.
    ChainValue column_value(int c) const {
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

  private:
    void check(int rc) {
        if (rc != SQLITE_OK) {
            fail_db(db_, *path_, "cannot bind a parameter");
        }
    }

    sqlite3* db_;
    const std::filesystem::path* path_;
    std::unique_ptr<sqlite3_stmt, Finalizer> stmt_;
};

void exec(sqlite3* db, const std::filesystem::path& path, const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
        std::string text = message != nullptr ? message : sqlite3_errmsg(db);
        sqlite3_free(message);
        fail(Errc::io, prefix(path) + "cannot execute '" + sql + "': " + text);
    }
}

// Throws unless `path` still names the file `id` (see Journal::check_file).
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

// BEGIN IMMEDIATE … COMMIT; rolled back unless committed. With `file`, checks first that the
// journal's path still names the file it opened. A committed transaction's time, from BEGIN
// IMMEDIATE (so the wait for the write lock counts) to COMMIT's return (synchronous=FULL: the
// WAL synced), goes to commit_latency_histogram(): what a runner waits for before it may move
// on (README "Metrics": gyrocal_journal_commit_duration_seconds). A rolled-back one does not.
class Transaction {
  public:
    Transaction(sqlite3* db, const std::filesystem::path& path, const JournalFileId* file = nullptr)
        : db_(db), path_(&path) {
        if (file != nullptr) {
            check_same_file(path, *file);
        }
        begun_ = std::chrono::steady_clock::now();
        exec(db_, *path_, "BEGIN IMMEDIATE");
    }
    Transaction(const Transaction&) = delete;
    Transaction& operator=(const Transaction&) = delete;
    ~Transaction() {
        if (active_) {
            sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
        }
    }
    void commit() {
        exec(db_, *path_, "COMMIT");
        active_ = false;
        commit_latency_histogram().observe(std::chrono::steady_clock::now() - begun_);
    }

  private:
    sqlite3* db_;
    const std::filesystem::path* path_;
    bool active_ = true;
    std::chrono::steady_clock::time_point begun_;
};

// Version 1 of the schema. The CHECKs mirror the enums of journal.hpp.
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE sessions (
    id                 TEXT PRIMARY KEY NOT NULL,
    state              TEXT NOT NULL CHECK (state IN ('created', 'running', 'paused',
                           'suspended', 'finished', 'aborted', 'broken')),
    station_file       TEXT NOT NULL,
    station_sha256     TEXT NOT NULL,
    station_snapshot   TEXT NOT NULL,
    procedure_file     TEXT NOT NULL,
    procedure_sha256   TEXT NOT NULL,
    procedure_snapshot TEXT NOT NULL,
    instrument_model   TEXT NOT NULL,
    instrument_serial  TEXT NOT NULL,
    operator           TEXT NOT NULL,
    unattended         INTEGER NOT NULL CHECK (unattended IN (0, 1)),
    created_at         TEXT NOT NULL,
    updated_at         TEXT NOT NULL,
    state_reason       TEXT NOT NULL DEFAULT '',
    broken_reason      TEXT
);
CREATE TABLE events (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL REFERENCES sessions (id),
    seq            INTEGER NOT NULL CHECK (seq >= 1),
    kind           TEXT NOT NULL CHECK (kind IN ('start', 'step', 'pause', 'suspend', 'resume',
                       'fault', 'prompt', 'confirm', 'abort', 'finish', 'broken')),
    reason         TEXT NOT NULL DEFAULT '',
    station_time_s REAL,
    wall_time      TEXT NOT NULL,
    UNIQUE (session_id, seq)
);
CREATE TABLE runs (
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    run_key      TEXT NOT NULL,
    run_index    INTEGER NOT NULL CHECK (run_index >= 0),
    state        TEXT NOT NULL CHECK (state IN ('started', 'committed')),
    started_at   TEXT NOT NULL,
    committed_at TEXT,
    PRIMARY KEY (session_id, run_key)
);
CREATE TABLE readings (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL,
    run_key        TEXT NOT NULL,
    reading_index  INTEGER NOT NULL CHECK (reading_index >= 0),
    trigger_id     INTEGER NOT NULL CHECK (trigger_id >= 0),
    station_time_s REAL,
    host_time      TEXT NOT NULL,
    item           TEXT NOT NULL CHECK (item IN ('K', 'Bs', 'E')),
    repeat         INTEGER,
    rate_deg_s     REAL,
    pointing       TEXT CHECK (pointing IN ('up', 'north', 'south', 'east', 'west')),
    point_deg      REAL,
    t_s            REAL,
    table_deg      REAL,
    gyro_counts    INTEGER,  -- the mean of the latched counts; SQLite keeps a fraction as REAL
    gyro_deg       REAL,
    UNIQUE (session_id, reading_index),
    FOREIGN KEY (session_id, run_key) REFERENCES runs (session_id, run_key)
);
CREATE INDEX readings_by_run ON readings (session_id, run_key);
CREATE TABLE results (
    session_id   TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    results_json TEXT NOT NULL
);
CREATE TABLE certificates (
    session_id TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    pdf        BLOB NOT NULL
);
PRAGMA user_version = 1;
)sql";
// Version 2: what a resumed session needs to make the same certificate as an uninterrupted
// one: the station time each run ended at (a virtual clock is moved back there), the
// laboratory with each reading (the certificate's conditions), and the flags raised, kept
// with their run (a discarded run's never appear).
constexpr const char* kMigrationV2 = R"sql(
ALTER TABLE runs ADD COLUMN end_station_time_s REAL;
ALTER TABLE readings ADD COLUMN temperature_c REAL;
ALTER TABLE readings ADD COLUMN humidity_pct REAL;
CREATE TABLE flags (
    id         INTEGER PRIMARY KEY,
    session_id TEXT NOT NULL REFERENCES sessions (id),
    run_key    TEXT,
    code       TEXT NOT NULL,
    message    TEXT NOT NULL
);
PRAGMA user_version = 2;
)sql";
// Version 3: each committed run's device statistics (issue 10), one row per device, and each
// reading's flags (raw.csv's flags column).
constexpr const char* kMigrationV3 = R"sql(
CREATE TABLE device_stats (
    id               INTEGER PRIMARY KEY,
    session_id       TEXT NOT NULL REFERENCES sessions (id),
    run_key          TEXT NOT NULL,
    role             TEXT NOT NULL,
    device           TEXT NOT NULL,
    requests         INTEGER NOT NULL,
    errors           INTEGER NOT NULL,
    timeouts         INTEGER NOT NULL,
    retries          INTEGER NOT NULL,
    reconnects       INTEGER NOT NULL,
    frames_lost      INTEGER NOT NULL,
    frames_duplicate INTEGER NOT NULL,
    frames_late      INTEGER NOT NULL,
    garbage          INTEGER NOT NULL,
    bad_checksums    INTEGER NOT NULL,
    last_error       TEXT NOT NULL
);
CREATE INDEX device_stats_by_session ON device_stats (session_id, id);
ALTER TABLE readings ADD COLUMN flags TEXT;  -- the reading's flag codes joined by ';'
PRAGMA user_version = 3;
)sql";
// Version 4 (issue 12, ISO/IEC 17025 7.5 and 7.8.8): a hash chain per session over every row
// that records an observation or an event (chain_seq, chain_hash; the session keeps its first
// link, chain_genesis, and its head), the certificates issued, the session's customer,
// laboratory, overrides and language, and the event kinds override, issue and reanalyse (the
// events table is rebuilt: SQLite cannot change a CHECK). Journal::open then links the old rows,
// in the order they were written, and sets user_version 4.
constexpr const char* kMigrationV4 = R"sql(
ALTER TABLE sessions ADD COLUMN instrument_manufacturer TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN customer_name TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN customer_address TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN laboratory_file TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN laboratory_snapshot TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN overrides TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN language TEXT NOT NULL DEFAULT 'zh-en';
ALTER TABLE sessions ADD COLUMN chain_genesis TEXT NOT NULL DEFAULT '';
ALTER TABLE sessions ADD COLUMN chain_head_seq INTEGER NOT NULL DEFAULT 0;
ALTER TABLE sessions ADD COLUMN chain_head_hash TEXT NOT NULL DEFAULT '';
CREATE TABLE events_v4 (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL REFERENCES sessions (id),
    seq            INTEGER NOT NULL CHECK (seq >= 1),
    kind           TEXT NOT NULL CHECK (kind IN ('start', 'step', 'pause', 'suspend', 'resume',
                       'fault', 'prompt', 'confirm', 'abort', 'finish', 'broken', 'override',
                       'issue', 'reanalyse')),
    reason         TEXT NOT NULL DEFAULT '',
    station_time_s REAL,
    wall_time      TEXT NOT NULL,
    chain_seq      INTEGER,
    chain_hash     TEXT,
    UNIQUE (session_id, seq)
);
INSERT INTO events_v4 (id, session_id, seq, kind, reason, station_time_s, wall_time)
    SELECT id, session_id, seq, kind, reason, station_time_s, wall_time FROM events;
DROP TABLE events;
ALTER TABLE events_v4 RENAME TO events;
ALTER TABLE readings ADD COLUMN chain_seq INTEGER;
ALTER TABLE readings ADD COLUMN chain_hash TEXT;
ALTER TABLE runs ADD COLUMN chain_seq INTEGER;  -- set when the run is committed
ALTER TABLE runs ADD COLUMN chain_hash TEXT;
ALTER TABLE flags ADD COLUMN chain_seq INTEGER;
ALTER TABLE flags ADD COLUMN chain_hash TEXT;
ALTER TABLE device_stats ADD COLUMN chain_seq INTEGER;
ALTER TABLE device_stats ADD COLUMN chain_hash TEXT;
CREATE INDEX flags_by_session ON flags (session_id, id);
CREATE TABLE issued_certificates (
    serial             INTEGER PRIMARY KEY CHECK (serial >= 1),
    number             TEXT NOT NULL UNIQUE,
    session_id         TEXT NOT NULL REFERENCES sessions (id),
    signatory          TEXT NOT NULL,
    signatory_function TEXT NOT NULL,
    issued_by          TEXT NOT NULL,
    issued_at          TEXT NOT NULL,
    replaces           TEXT NOT NULL DEFAULT '',
    correction         TEXT NOT NULL CHECK (correction IN ('', 'amendment', 'substitution')),
    reason             TEXT NOT NULL DEFAULT '',
    pdf                BLOB NOT NULL,
    xml                TEXT NOT NULL DEFAULT '',
    chain_seq          INTEGER,
    chain_hash         TEXT
);
CREATE INDEX issued_by_session ON issued_certificates (session_id, serial);
-- The links of the readings a discarded run took with it (discard_uncommitted_run): their place
-- in the chain and their hash, so the chain still verifies without them.
CREATE TABLE chain_discarded (
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    chain_seq    INTEGER NOT NULL,
    table_name   TEXT NOT NULL,
    row_id       INTEGER NOT NULL,
    chain_hash   TEXT NOT NULL,
    discarded_at TEXT NOT NULL,
    PRIMARY KEY (session_id, chain_seq)
);
-- The draft certificate's DCC (certificate.xml) beside its PDF.
ALTER TABLE certificates ADD COLUMN xml TEXT NOT NULL DEFAULT '';
)sql";
static_assert(kSchemaVersion == 4, "add the migration to the new version");

// A version 4 UUID from the kernel's random source.
std::string random_uuid(const std::filesystem::path& path) {
    std::array<unsigned char, 16> b{};
    std::FILE* f = std::fopen("/dev/urandom", "rb");
    const bool ok = f != nullptr && std::fread(b.data(), 1, b.size(), f) == b.size();
    if (f != nullptr) {
        std::fclose(f);
    }
    if (!ok) {
        fail(Errc::io, prefix(path) + "cannot read /dev/urandom for the journal's identity");
    }
    b[6] = static_cast<unsigned char>((b[6] & 0x0f) | 0x40);
    b[8] = static_cast<unsigned char>((b[8] & 0x3f) | 0x80);
    std::string out;
    constexpr const char* kHex = "0123456789abcdef";
    for (std::size_t i = 0; i < b.size(); ++i) {
        if (i == 4 || i == 6 || i == 8 || i == 10) {
            out += '-';
        }
        out += kHex[b[i] >> 4];
        out += kHex[b[i] & 0x0f];
    }
    return out;
}

// Issue 30 item 9: the identity, drawn once; a second writer racing here keeps the first's.
void ensure_identity(sqlite3* db, const std::filesystem::path& path) {
    exec(db, path,
         "CREATE TABLE IF NOT EXISTS journal_identity (one INTEGER PRIMARY KEY CHECK (one = 1), "
         "uuid TEXT NOT NULL, created_at TEXT NOT NULL)");
    Statement s(db, path,
                "INSERT OR IGNORE INTO journal_identity (one, uuid, created_at) VALUES (1, ?, ?)");
    s.text(1, random_uuid(path)).text(2, utc_now());
    s.run();
}

constexpr const char* kProcedureFilesTable = R"sql(
CREATE TABLE IF NOT EXISTS procedure_files (
    session_id TEXT NOT NULL REFERENCES sessions (id),
    ord        INTEGER NOT NULL,
    name       TEXT NOT NULL,
    sha256     TEXT NOT NULL,
    text       TEXT NOT NULL,
    PRIMARY KEY (session_id, ord)
);
)sql";

// The chained tables: every column but chain_hash, in the order they are encoded, and how a
// row is named in a report.
struct ChainTable {
    const char* name;
    const char* columns;
    const char* key;  // an SQL expression
};
constexpr std::array<ChainTable, 6> kChainTables{{
    {"events", "id, session_id, seq, kind, reason, station_time_s, wall_time, chain_seq",
     "CAST(id AS TEXT)"},
    {"readings",
     "id, session_id, run_key, reading_index, trigger_id, station_time_s, host_time, item, "
     "repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, gyro_counts, gyro_deg, "
     "temperature_c, humidity_pct, flags, chain_seq",
     "CAST(id AS TEXT)"},
    {"runs",
     "session_id, run_key, run_index, state, started_at, committed_at, end_station_time_s, "
     "chain_seq",
     "'''' || run_key || ''''"},
    {"flags", "id, session_id, run_key, code, message, chain_seq", "CAST(id AS TEXT)"},
    {"device_stats",
     "id, session_id, run_key, role, device, requests, errors, timeouts, retries, reconnects, "
     "frames_lost, frames_duplicate, frames_late, garbage, bad_checksums, last_error, chain_seq",
     "CAST(id AS TEXT)"},
    {"issued_certificates",
     "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, "
     "replaces, correction, reason, pdf, xml, chain_seq",
     "CAST(serial AS TEXT)"},
}};
enum ChainTableIndex : std::size_t { kEvents, kReadings, kRuns, kFlags, kDeviceStats, kIssued };

// The session's immutable identity: link 0 of its chain.
constexpr const char* kIdentityColumns =
    "id, station_file, station_sha256, station_snapshot, procedure_file, procedure_sha256, "
    "procedure_snapshot, instrument_model, instrument_serial, operator, unattended, created_at, "
    "instrument_manufacturer, customer_name, customer_address, laboratory_file, "
    "laboratory_snapshot, overrides, language";

const std::string kZeroHash(64, '0');

std::vector<std::string> split_columns(std::string_view list) {
    std::vector<std::string> out;
    while (!list.empty()) {
        const auto comma = list.find(',');
        std::string_view name = list.substr(0, comma);
        while (!name.empty() && name.front() == ' ') {
            name.remove_prefix(1);
        }
        out.emplace_back(name);
        list.remove_prefix(comma == std::string_view::npos ? list.size() : comma + 1);
    }
    return out;
}

// chain_bytes of the columns `names` of a statement's row, read from column `first` on.
std::string row_bytes(std::string_view table, const std::vector<std::string>& names,
                      const Statement& s, int first) {
    std::vector<std::pair<std::string, ChainValue>> columns;
    columns.reserve(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
        columns.emplace_back(names[i], s.column_value(first + static_cast<int>(i)));
    }
    return chain_bytes(table, columns);
}

// Link 0: chain_link(64 zeros, the session's identity).
std::optional<std::string> session_genesis(sqlite3* db, const std::filesystem::path& path,
                                           std::string_view id) {
    Statement s(db, path,
                std::string{"SELECT "} + kIdentityColumns + " FROM sessions WHERE id = ?");
    s.text(1, id);
    if (!s.step()) {
        return std::nullopt;
    }
    return chain_link(kZeroHash, row_bytes("sessions", split_columns(kIdentityColumns), s, 0));
}

void start_chain(sqlite3* db, const std::filesystem::path& path, std::string_view id) {
    const auto genesis = session_genesis(db, path, id);
    if (!genesis) {
        fail(Errc::invalid_state, prefix(path) + "no session '" + std::string{id} + "'");
    }
    Statement s(db, path,
                "UPDATE sessions SET chain_genesis = ?, chain_head_seq = 0, chain_head_hash = ? "
                "WHERE id = ?");
    s.text(1, *genesis).text(2, *genesis).text(3, id);
    s.run();
}

// Makes the row `rowid` of `table` the session's next link and moves the head to it; inside
// the transaction that wrote the row.
void link_row(sqlite3* db, const std::filesystem::path& path, ChainTableIndex table,
              std::int64_t rowid, std::string_view session_id) {
    const ChainTable& t = kChainTables[table];
    std::int64_t seq = 0;
    std::string previous;
    {
        Statement s(db, path, "SELECT chain_head_seq, chain_head_hash FROM sessions WHERE id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            fail(Errc::invalid_state,
                 prefix(path) + "no session '" + std::string{session_id} + "'");
        }
        seq = s.column_integer(0) + 1;
        previous = s.column_text(1);
    }
    {
        Statement s(db, path,
                    std::string{"UPDATE "} + t.name + " SET chain_seq = ? WHERE rowid = ?");
        s.integer(1, seq).integer(2, rowid);
        s.run();
    }
    std::string hash;
    {
        // Read back as stored, so the bytes are the ones verify() will read.
        Statement s(db, path,
                    std::string{"SELECT "} + t.columns + " FROM " + t.name + " WHERE rowid = ?");
        s.integer(1, rowid);
        if (!s.step()) {
            fail(Errc::io, prefix(path) + "cannot read back " + t.name + " row " +
                               std::to_string(rowid) + " to chain it");
        }
        hash = chain_link(previous, row_bytes(t.name, split_columns(t.columns), s, 0));
    }
    {
        Statement s(db, path,
                    std::string{"UPDATE "} + t.name + " SET chain_hash = ? WHERE rowid = ?");
        s.text(1, hash).integer(2, rowid);
        s.run();
    }
    Statement s(db, path,
                "UPDATE sessions SET chain_head_seq = ?, chain_head_hash = ? WHERE id = ?");
    s.integer(1, seq).text(2, hash).text(3, session_id);
    s.run();
}

// The migration to 4 links every session's old rows in the order they were written: by time
// (events' wall_time, readings' host_time, runs' committed_at; a run's flags and device
// statistics with its commit, a flag raised between runs after the flag stored before it and
// that flag's run's rows), ties in the order readings, events, runs, flags, device_stats, flags
// between runs, then by id.
void chain_old_rows(sqlite3* db, const std::filesystem::path& path) {
    std::vector<std::pair<std::string, std::string>> sessions;  // id, created_at
    {
        Statement s(db, path, "SELECT id, created_at FROM sessions ORDER BY created_at, id");
        while (s.step()) {
            sessions.emplace_back(s.column_text(0), s.column_text(1));
        }
    }
    struct Row {
        std::string time;
        int rank = 0;
        std::int64_t rowid = 0;
        ChainTableIndex table = kEvents;
    };
    for (const auto& [id, created_at] : sessions) {
        start_chain(db, path, id);
        std::vector<Row> rows;
        const auto collect = [&](const char* sql, int rank, ChainTableIndex table) {
            Statement s(db, path, sql);
            s.text(1, id);
            while (s.step()) {
                rows.push_back({s.column_text(0), rank, s.column_integer(1), table});
            }
        };
        collect("SELECT host_time, id FROM readings WHERE session_id = ?", 0, kReadings);
        collect("SELECT wall_time, id FROM events WHERE session_id = ?", 1, kEvents);
        collect(
            "SELECT committed_at, rowid FROM runs WHERE session_id = ? AND state = "
            "'committed'",
            2, kRuns);
        collect(
            "SELECT COALESCE(r.committed_at, ''), d.id FROM device_stats d LEFT JOIN runs r "
            "ON r.session_id = d.session_id AND r.run_key = d.run_key WHERE d.session_id = ?",
            4, kDeviceStats);
        {
            Statement s(db, path,
                        "SELECT f.run_key IS NULL, COALESCE(r.committed_at, ''), f.id FROM flags "
                        "f LEFT JOIN runs r ON r.session_id = f.session_id AND r.run_key = "
                        "f.run_key WHERE f.session_id = ? ORDER BY f.id");
            s.text(1, id);
            std::string last = created_at;
            while (s.step()) {
                const bool between_runs = s.column_integer(0) != 0;
                if (!between_runs) {
                    last = s.column_text(1);
                }
                // A flag between runs was appended after the commit, and its devices' rows,
                // of the flag before it.
                rows.push_back({last, between_runs ? 5 : 3, s.column_integer(2), kFlags});
            }
        }
        std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
            return std::tie(a.time, a.rank, a.rowid) < std::tie(b.time, b.rank, b.rowid);
        });
        for (const auto& r : rows) {
            link_row(db, path, r.table, r.rowid, id);
        }
    }
}

analysis::Item parse_item(std::string_view text) {
    if (text == "K") {
        return analysis::Item::K;
    }
    if (text == "Bs") {
        return analysis::Item::Bs;
    }
    return analysis::Item::E;
}

constexpr const char* kSessionColumns =
    "id, state, station_file, station_sha256, station_snapshot, procedure_file, "
    "procedure_sha256, procedure_snapshot, instrument_model, instrument_serial, operator, "
    "unattended, created_at, updated_at, state_reason, broken_reason, instrument_manufacturer, "
    "customer_name, customer_address, laboratory_file, laboratory_snapshot, overrides, language";

SessionRecord read_session(const Statement& s) {
    SessionRecord r;
    r.id = s.column_text(0);
    r.state = parse_session_state(s.column_text(1)).value_or(SessionState::broken);
    r.station_file = s.column_text(2);
    r.station_sha256 = s.column_text(3);
    r.station_snapshot = s.column_text(4);
    r.procedure_file = s.column_text(5);
    r.procedure_sha256 = s.column_text(6);
    r.procedure_snapshot = s.column_text(7);
    r.instrument_model = s.column_text(8);
    r.instrument_serial = s.column_text(9);
    r.operator_name = s.column_text(10);
    r.unattended = s.column_integer(11) != 0;
    r.created_at = s.column_text(12);
    r.updated_at = s.column_text(13);
    r.state_reason = s.column_text(14);
    r.broken_reason = s.column_text(15);
    r.instrument_manufacturer = s.column_text(16);
    r.customer_name = s.column_text(17);
    r.customer_address = s.column_text(18);
    r.laboratory_file = s.column_text(19);
    r.laboratory_snapshot = s.column_text(20);
    r.overrides = s.column_text(21);
    r.language = s.column_text(22);
    return r;
}

std::optional<SessionState> session_state(sqlite3* db, const std::filesystem::path& path,
                                          std::string_view id) {
    Statement s(db, path, "SELECT state FROM sessions WHERE id = ?");
    s.text(1, id);
    if (!s.step()) {
        return std::nullopt;
    }
    return parse_session_state(s.column_text(0));
}

void require_session(sqlite3* db, const std::filesystem::path& path, std::string_view id) {
    if (!session_state(db, path, id)) {
        fail(Errc::invalid_state, prefix(path) + "no session '" + std::string{id} + "'");
    }
}

std::optional<RunState> run_state(sqlite3* db, const std::filesystem::path& path,
                                  std::string_view id, std::string_view key) {
    Statement s(db, path, "SELECT state FROM runs WHERE session_id = ? AND run_key = ?");
    s.text(1, id).text(2, key);
    if (!s.step()) {
        return std::nullopt;
    }
    return s.column_text(0) == "committed" ? RunState::committed : RunState::started;
}

std::string describe_run(std::string_view id, std::string_view key) {
    return "run '" + std::string{key} + "' of session '" + std::string{id} + "'";
}

Event insert_event(sqlite3* db, const std::filesystem::path& path, std::string_view id,
                   EventKind kind, std::string_view reason, std::optional<double> station_time_s) {
    Event e;
    e.session_id = std::string{id};
    e.kind = kind;
    e.reason = std::string{reason};
    e.station_time_s = station_time_s;
    e.wall_time = utc_now();
    {
        Statement s(db, path, "SELECT COALESCE(MAX(seq), 0) + 1 FROM events WHERE session_id = ?");
        s.text(1, id);
        s.step();
        e.seq = s.column_integer(0);
    }
    Statement s(db, path,
                "INSERT INTO events (session_id, seq, kind, reason, station_time_s, wall_time) "
                "VALUES (?, ?, ?, ?, ?, ?)");
    s.text(1, id)
        .integer(2, e.seq)
        .text(3, to_string(kind))
        .text(4, reason)
        .opt_real(5, station_time_s)
        .text(6, e.wall_time);
    s.run();
    e.id = sqlite3_last_insert_rowid(db);
    link_row(db, path, kEvents, e.id, id);
    return e;
}

void update_state(sqlite3* db, const std::filesystem::path& path, std::string_view id,
                  SessionState state, std::string_view reason) {
    const auto current = session_state(db, path, id);
    if (!current) {
        fail(Errc::invalid_state, prefix(path) + "no session '" + std::string{id} + "'");
    }
    if (is_final(*current) && *current != state) {
        fail(Errc::invalid_state, prefix(path) + "session '" + std::string{id} + "' is " +
                                      std::string{to_string(*current)} + "; it cannot become " +
                                      std::string{to_string(state)});
    }
    Statement s(db, path,
                "UPDATE sessions SET state = ?, state_reason = ?, updated_at = ?, "
                "broken_reason = CASE WHEN ? THEN ? ELSE broken_reason END WHERE id = ?");
    const bool broken = state == SessionState::broken;
    s.text(1, to_string(state))
        .text(2, reason)
        .text(3, utc_now())
        .integer(4, broken ? 1 : 0)
        .text(5, reason)
        .text(6, id);
    s.run();
}

std::vector<RunRecord> select_runs(sqlite3* db, const std::filesystem::path& path,
                                   std::string_view id, bool committed_only) {
    Statement s(db, path,
                committed_only
                    ? "SELECT run_key, run_index, state, started_at, committed_at, "
                      "end_station_time_s FROM runs "
                      "WHERE session_id = ? AND state = 'committed' ORDER BY run_index, run_key"
                    : "SELECT run_key, run_index, state, started_at, committed_at, "
                      "end_station_time_s FROM runs "
                      "WHERE session_id = ? ORDER BY run_index, run_key");
    s.text(1, id);
    std::vector<RunRecord> runs;
    while (s.step()) {
        RunRecord r;
        r.run_key = s.column_text(0);
        r.run_index = s.column_integer(1);
        r.state = s.column_text(2) == "committed" ? RunState::committed : RunState::started;
        r.started_at = s.column_text(3);
        r.committed_at = s.column_text(4);
        r.end_station_time_s = s.column_opt_real(5);
        runs.push_back(std::move(r));
    }
    return runs;
}

void insert_flag(sqlite3* db, const std::filesystem::path& path, std::string_view session_id,
                 std::optional<std::string_view> run_key, const analysis::Flag& flag) {
    Statement s(db, path,
                "INSERT INTO flags (session_id, run_key, code, message) VALUES (?, ?, ?, ?)");
    s.text(1, session_id).opt_text(2, run_key).text(3, flag.code).text(4, flag.message);
    s.run();
    link_row(db, path, kFlags, sqlite3_last_insert_rowid(db), session_id);
}

void insert_device_stats(sqlite3* db, const std::filesystem::path& path,
                         std::string_view session_id, std::string_view run_key,
                         const RunDeviceStats& d) {
    Statement s(db, path,
                "INSERT INTO device_stats (session_id, run_key, role, device, requests, errors, "
                "timeouts, retries, reconnects, frames_lost, frames_duplicate, frames_late, "
                "garbage, bad_checksums, last_error) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    const auto& x = d.stats;
    const auto count = [](std::uint64_t v) { return static_cast<std::int64_t>(v); };
    s.text(1, session_id).text(2, run_key).text(3, d.role).text(4, d.device);
    s.integer(5, count(x.requests)).integer(6, count(x.errors)).integer(7, count(x.timeouts));
    s.integer(8, count(x.retries)).integer(9, count(x.reconnects));
    s.integer(10, count(x.frames_lost)).integer(11, count(x.frames_duplicate));
    s.integer(12, count(x.frames_late)).integer(13, count(x.garbage));
    s.integer(14, count(x.bad_checksums)).text(15, x.last_error);
    s.run();
    link_row(db, path, kDeviceStats, sqlite3_last_insert_rowid(db), session_id);
}

}  // namespace

std::string_view to_string(SessionState state) {
    switch (state) {
        case SessionState::created:
            return "created";
        case SessionState::running:
            return "running";
        case SessionState::paused:
            return "paused";
        case SessionState::suspended:
            return "suspended";
        case SessionState::finished:
            return "finished";
        case SessionState::aborted:
            return "aborted";
        case SessionState::broken:
            return "broken";
    }
    return "?";
}

std::optional<SessionState> parse_session_state(std::string_view text) {
    for (auto s : {SessionState::created, SessionState::running, SessionState::paused,
                   SessionState::suspended, SessionState::finished, SessionState::aborted,
                   SessionState::broken}) {
        if (text == to_string(s)) {
            return s;
        }
    }
    return std::nullopt;
}

bool is_final(SessionState state) {
    return state == SessionState::finished || state == SessionState::aborted ||
           state == SessionState::broken;
}

std::string_view to_string(EventKind kind) {
    switch (kind) {
        case EventKind::start:
            return "start";
        case EventKind::step:
            return "step";
        case EventKind::pause:
            return "pause";
        case EventKind::suspend:
            return "suspend";
        case EventKind::resume:
            return "resume";
        case EventKind::fault:
            return "fault";
        case EventKind::prompt:
            return "prompt";
        case EventKind::confirm:
            return "confirm";
        case EventKind::abort:
            return "abort";
        case EventKind::finish:
            return "finish";
        case EventKind::broken:
            return "broken";
        case EventKind::override:
            return "override";
        case EventKind::issue:
            return "issue";
        case EventKind::reanalyse:
            return "reanalyse";
    }
    return "?";
}

std::optional<EventKind> parse_event_kind(std::string_view text) {
    for (auto k : {EventKind::start, EventKind::step, EventKind::pause, EventKind::suspend,
                   EventKind::resume, EventKind::fault, EventKind::prompt, EventKind::confirm,
                   EventKind::abort, EventKind::finish, EventKind::broken, EventKind::override,
                   EventKind::issue, EventKind::reanalyse}) {
        if (text == to_string(k)) {
            return k;
        }
    }
    return std::nullopt;
}

std::string_view to_string(RunState state) {
    return state == RunState::committed ? "committed" : "started";
}

std::optional<std::size_t> first_unfinished_run(const std::vector<std::string>& plan_keys,
                                                const std::set<std::string>& committed) {
    for (std::size_t i = 0; i < plan_keys.size(); ++i) {
        if (committed.count(plan_keys[i]) == 0) {
            return i;
        }
    }
    return std::nullopt;
}

std::string utc_now() {
    const auto now = std::chrono::system_clock::now();
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() %
        1000;
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::array<char, 64> buf{};
    std::snprintf(buf.data(), buf.size(), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms));
    return buf.data();
}

void Journal::Closer::operator()(sqlite3* db) const {
    sqlite3_close_v2(db);
}

Journal::Journal(std::filesystem::path path, std::unique_ptr<sqlite3, Closer> db)
    : path_(std::move(path)), db_(std::move(db)) {}
Journal::Journal(Journal&&) noexcept = default;
Journal& Journal::operator=(Journal&&) noexcept = default;
Journal::~Journal() = default;

LatencyHistogram::Snapshot Journal::commit_latency() const {
    return commit_latency_histogram().snapshot();
}

Result<Journal> Journal::open(const std::filesystem::path& path) {
    return guard([&]() -> Journal {
        sqlite3* raw = nullptr;
        const int rc = sqlite3_open_v2(path.c_str(), &raw,
                                       SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
        std::unique_ptr<sqlite3, Closer> db(raw);
        if (rc != SQLITE_OK) {
            fail(Errc::io, prefix(path) + "cannot open: " +
                               (raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
        }
        sqlite3_extended_result_codes(db.get(), 1);
        sqlite3_busy_timeout(db.get(), 5000);
        // SQLite falls back to reading a file it cannot write (read-only, immutable, on a
        // read-only mount); a journal that cannot record must stop the daemon at start, not
        // fault its sessions later.
        const int access_error = ::access(path.c_str(), W_OK) != 0 ? errno : 0;
        if (sqlite3_db_readonly(db.get(), "main") == 1 || access_error != 0) {
            fail(Errc::io, prefix(path) + "is read-only (" +
                               (access_error != 0 ? std::strerror(access_error)
                                                  : "SQLite could open it only for reading") +
                               "): the journal must be writable");
        }
        const auto folder = path.has_parent_path() ? path.parent_path() : ".";
        if (::access(folder.c_str(), W_OK) != 0) {
            fail(Errc::io, prefix(path) + "its folder " + folder.string() + " is not writable (" +
                               std::strerror(errno) +
                               "): SQLite keeps its -wal and -shm files there");
        }

        // Reading the version is the first access to the file: a file that is not a database
        // fails here, before anything is written to it.
        int version = 0;
        {
            Statement s(db.get(), path, "PRAGMA user_version");
            s.step();
            version = static_cast<int>(s.column_integer(0));
        }
        if (version > kSchemaVersion) {
            fail(Errc::not_supported, prefix(path) + "schema version " + std::to_string(version) +
                                          " is newer than this program's (" +
                                          std::to_string(kSchemaVersion) +
                                          "); use a newer gyrocal");
        }
        {
            Statement s(db.get(), path, "PRAGMA journal_mode = WAL");
            s.step();
            if (s.column_text(0) != "wal") {
                fail(Errc::io, prefix(path) + "cannot use WAL mode (journal_mode is '" +
                                   s.column_text(0) + "')");
            }
        }
        exec(db.get(), path, "PRAGMA synchronous = FULL");
        exec(db.get(), path, "PRAGMA foreign_keys = ON");
        if (version < kSchemaVersion) {
            // Create or migrate in one transaction; another process may have done it since
            // the version was read.
            Transaction tx(db.get(), path);
            int current = 0;
            {
                Statement s(db.get(), path, "PRAGMA user_version");
                s.step();
                current = static_cast<int>(s.column_integer(0));
            }
            if (current == 0) {
                exec(db.get(), path, kSchemaV1);
                current = 1;
            }
            if (current == 1) {
                exec(db.get(), path, kMigrationV2);
                current = 2;
            }
            if (current == 2) {
                exec(db.get(), path, kMigrationV3);
                current = 3;
            }
            if (current == 3) {
                exec(db.get(), path, kMigrationV4);
                chain_old_rows(db.get(), path);
                exec(db.get(), path, "PRAGMA user_version = 4");
            }
            tx.commit();
        }
        // Issue 30 item 10: the procedure's files, each as the compile read it. Beside the
        // chain, not in it: their texts concatenate to the chained procedure_snapshot, which
        // the daemon checks before it compiles from them, so an edit of this table is refused
        // as an edit of the snapshot would be named by verify.
        exec(db.get(), path, kProcedureFilesTable);
        ensure_identity(db.get(), path);
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0) {
            fail(Errc::io, prefix(path) + "cannot stat: " + std::strerror(errno));
        }
        Journal journal(path, std::move(db));
        journal.file_ = {static_cast<std::uint64_t>(st.st_dev),
                         static_cast<std::uint64_t>(st.st_ino)};
        return journal;
    });
}

Result<void> Journal::check_file() const {
    return guard([&] { check_same_file(path_, file_); });
}

Result<std::string> Journal::journal_mode() const {
    return guard([&] {
        Statement s(db_.get(), path_, "PRAGMA journal_mode");
        s.step();
        return s.column_text(0);
    });
}

Result<int> Journal::synchronous() const {
    return guard([&] {
        Statement s(db_.get(), path_, "PRAGMA synchronous");
        s.step();
        return static_cast<int>(s.column_integer(0));
    });
}

Result<int> Journal::schema_version() const {
    return guard([&] {
        Statement s(db_.get(), path_, "PRAGMA user_version");
        s.step();
        return static_cast<int>(s.column_integer(0));
    });
}

Result<void> Journal::create_session(const SessionRecord& r) {
    return guard([&] {
        if (r.id.empty()) {
            fail(Errc::invalid_state, prefix(path_) + "a session needs an id");
        }
        Transaction tx(db_.get(), path_, &file_);
        if (session_state(db_.get(), path_, r.id)) {
            fail(Errc::invalid_state, prefix(path_) + "session '" + r.id + "' already exists");
        }
        const std::string now = utc_now();
        Statement s(db_.get(), path_,
                    std::string{"INSERT INTO sessions ("} + kSessionColumns +
                        ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                        "?, ?)");
        s.text(1, r.id)
            .text(2, to_string(r.state))
            .text(3, r.station_file)
            .text(4, r.station_sha256)
            .text(5, r.station_snapshot)
            .text(6, r.procedure_file)
            .text(7, r.procedure_sha256)
            .text(8, r.procedure_snapshot)
            .text(9, r.instrument_model)
            .text(10, r.instrument_serial)
            .text(11, r.operator_name)
            .integer(12, r.unattended ? 1 : 0)
            .text(13, r.created_at.empty() ? now : r.created_at)
            .text(14, r.updated_at.empty() ? now : r.updated_at)
            .text(15, r.state_reason)
            .opt_text(16, r.broken_reason.empty()
                              ? std::nullopt
                              : std::optional<std::string_view>{r.broken_reason})
            .text(17, r.instrument_manufacturer)
            .text(18, r.customer_name)
            .text(19, r.customer_address)
            .text(20, r.laboratory_file)
            .text(21, r.laboratory_snapshot)
            .text(22, r.overrides)
            .text(23, r.language);
        s.run();
        for (std::size_t i = 0; i < r.procedure_files.size(); ++i) {
            const ProcedureFile& f = r.procedure_files[i];
            Statement p(db_.get(), path_,
                        "INSERT INTO procedure_files (session_id, ord, name, sha256, text) "
                        "VALUES (?, ?, ?, ?, ?)");
            p.text(1, r.id)
                .integer(2, static_cast<std::int64_t>(i))
                .text(3, f.name)
                .text(4, f.sha256)
                .text(5, f.text);
            p.run();
        }
        start_chain(db_.get(), path_, r.id);
        tx.commit();
    });
}

Result<std::string> Journal::identity() const {
    return guard([&] {
        Statement t(db_.get(), path_,
                    "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = "
                    "'journal_identity'");
        if (!t.step()) {
            return std::string{};  // read-only, never opened by a daemon of issue 30
        }
        Statement s(db_.get(), path_, "SELECT uuid FROM journal_identity WHERE one = 1");
        return s.step() ? s.column_text(0) : std::string{};
    });
}

Result<std::vector<ProcedureFile>> Journal::procedure_files(std::string_view id) const {
    return guard([&] {
        std::vector<ProcedureFile> out;
        {
            // A journal opened read-only that no daemon of issue 30 has opened lacks it.
            Statement t(db_.get(), path_,
                        "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = "
                        "'procedure_files'");
            if (!t.step()) {
                return out;
            }
        }
        Statement s(db_.get(), path_,
                    "SELECT name, sha256, text FROM procedure_files WHERE session_id = ? "
                    "ORDER BY ord");
        s.text(1, id);
        while (s.step()) {
            out.push_back({s.column_text(0), s.column_text(1), s.column_text(2)});
        }
        return out;
    });
}

Result<SessionRecord> Journal::session(std::string_view id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    std::string{"SELECT "} + kSessionColumns + " FROM sessions WHERE id = ?");
        s.text(1, id);
        if (!s.step()) {
            fail(Errc::invalid_state, prefix(path_) + "no session '" + std::string{id} + "'");
        }
        return read_session(s);
    });
}

Result<std::vector<SessionSummary>> Journal::list_sessions() const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT id, state, procedure_file, instrument_model, instrument_serial, "
                    "operator, created_at, updated_at, station_file FROM sessions "
                    "ORDER BY created_at, id");
        std::vector<SessionSummary> out;
        while (s.step()) {
            SessionSummary m;
            m.id = s.column_text(0);
            m.state = parse_session_state(s.column_text(1)).value_or(SessionState::broken);
            m.procedure_file = s.column_text(2);
            m.instrument_model = s.column_text(3);
            m.instrument_serial = s.column_text(4);
            m.operator_name = s.column_text(5);
            m.created_at = s.column_text(6);
            m.updated_at = s.column_text(7);
            m.station_file = s.column_text(8);
            out.push_back(std::move(m));
        }
        return out;
    });
}

Result<std::vector<SessionRecord>> Journal::unfinished_sessions() const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    std::string{"SELECT "} + kSessionColumns +
                        " FROM sessions WHERE state IN ('running', 'paused', 'suspended') "
                        "ORDER BY created_at, id");
        std::vector<SessionRecord> out;
        while (s.step()) {
            out.push_back(read_session(s));
        }
        return out;
    });
}

Result<void> Journal::set_state(std::string_view id, SessionState state, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        update_state(db_.get(), path_, id, state, reason);
        tx.commit();
    });
}

Result<void> Journal::mark_broken(std::string_view id, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        update_state(db_.get(), path_, id, SessionState::broken, reason);
        insert_event(db_.get(), path_, id, EventKind::broken, reason, std::nullopt);
        tx.commit();
    });
}

Result<void> Journal::mark_reanalysed(std::string_view id, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto current = session_state(db_.get(), path_, id);
        if (!current || (*current != SessionState::broken && *current != SessionState::finished)) {
            fail(Errc::invalid_state,
                 prefix(path_) + "session '" + std::string{id} + "' is " +
                     (current ? std::string{to_string(*current)} : std::string{"not there"}) +
                     ": only a broken or finished session is reanalysed");
        }
        // The one way out of broken (issue 30 item 4): its results made from the record. The
        // broken reason stays, the reanalyse event says what made it finished.
        Statement s(db_.get(), path_,
                    "UPDATE sessions SET state = 'finished', state_reason = ?, updated_at = ? "
                    "WHERE id = ?");
        s.text(1, "reanalysed").text(2, utc_now()).text(3, id);
        s.run();
        insert_event(db_.get(), path_, id, EventKind::reanalyse, reason, std::nullopt);
        tx.commit();
    });
}

Result<Event> Journal::append_event(std::string_view session_id, EventKind kind,
                                    std::string_view reason, std::optional<double> station_time_s) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Event e = insert_event(db_.get(), path_, session_id, kind, reason, station_time_s);
        tx.commit();
        return e;
    });
}

Result<std::vector<Event>> Journal::events(std::string_view session_id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT id, seq, kind, reason, station_time_s, wall_time FROM events "
                    "WHERE session_id = ? ORDER BY seq");
        s.text(1, session_id);
        std::vector<Event> out;
        while (s.step()) {
            Event e;
            e.id = s.column_integer(0);
            e.session_id = std::string{session_id};
            e.seq = s.column_integer(1);
            e.kind = parse_event_kind(s.column_text(2)).value_or(EventKind::fault);
            e.reason = s.column_text(3);
            e.station_time_s = s.column_opt_real(4);
            e.wall_time = s.column_text(5);
            out.push_back(std::move(e));
        }
        return out;
    });
}

Result<void> Journal::begin_run(std::string_view session_id, std::string_view run_key,
                                std::int64_t run_index) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        if (const auto state = run_state(db_.get(), path_, session_id, run_key)) {
            fail(Errc::invalid_state, prefix(path_) + describe_run(session_id, run_key) +
                                          " is already " + std::string{to_string(*state)});
        }
        Statement s(db_.get(), path_,
                    "INSERT INTO runs (session_id, run_key, run_index, state, started_at) "
                    "VALUES (?, ?, ?, 'started', ?)");
        s.text(1, session_id).text(2, run_key).integer(3, run_index).text(4, utc_now());
        s.run();
        tx.commit();
    });
}

Result<void> Journal::commit_reading(std::string_view session_id, const JournalReading& r) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, r.run_key);
        if (!state) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, r.run_key) + " was not begun");
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, r.run_key) + " is already committed");
        }
        {
            Statement s(db_.get(), path_,
                        "SELECT run_key FROM readings WHERE session_id = ? AND reading_index = ?");
            s.text(1, session_id).integer(2, r.reading_index);
            if (s.step()) {
                fail(Errc::invalid_state, prefix(path_) + "session '" + std::string{session_id} +
                                              "' already holds reading " +
                                              std::to_string(r.reading_index) + " (run '" +
                                              s.column_text(0) + "')");
            }
        }
        const auto& x = r.reading;
        Statement s(db_.get(), path_,
                    "INSERT INTO readings (session_id, run_key, reading_index, trigger_id, "
                    "station_time_s, host_time, item, repeat, rate_deg_s, pointing, point_deg, "
                    "t_s, table_deg, gyro_counts, gyro_deg, temperature_c, humidity_pct, flags) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        std::string flags;
        for (const auto& f : x.flags) {
            flags += (flags.empty() ? "" : ";") + f;
        }
        s.text(1, session_id)
            .text(2, r.run_key)
            .integer(3, r.reading_index)
            .integer(4, static_cast<std::int64_t>(r.trigger_id))
            .opt_real(5, r.station_time_s)
            .text(6, r.host_time.empty() ? utc_now() : r.host_time)
            .text(7, analysis::to_string(x.item))
            .opt_integer(8, x.repeat ? std::optional<std::int64_t>{*x.repeat} : std::nullopt)
            .opt_real(9, x.rate_deg_s)
            .opt_text(10, x.pointing ? std::optional<std::string_view>{to_string(*x.pointing)}
                                     : std::nullopt)
            .opt_real(11, x.point_deg)
            .opt_real(12, x.t_s)
            .opt_real(13, x.table_deg)
            .opt_real(14, x.gyro_counts)
            .opt_real(15, x.gyro_deg)
            .opt_real(16, r.temperature_c)
            .opt_real(17, r.humidity_pct)
            .text(18, flags);
        s.run();
        link_row(db_.get(), path_, kReadings, sqlite3_last_insert_rowid(db_.get()), session_id);
        tx.commit();  // synchronous=FULL: the WAL is synced before COMMIT returns
    });
}

Result<void> Journal::commit_run(std::string_view session_id, std::string_view run_key,
                                 std::optional<double> end_station_time_s,
                                 std::span<const analysis::Flag> flags,
                                 std::span<const RunDeviceStats> device_stats) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, run_key);
        if (!state) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, run_key) + " was not begun");
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, run_key) + " is already committed");
        }
        Statement s(db_.get(), path_,
                    "UPDATE runs SET state = 'committed', committed_at = ?, end_station_time_s = ? "
                    "WHERE session_id = ? AND run_key = ?");
        s.text(1, utc_now()).opt_real(2, end_station_time_s).text(3, session_id).text(4, run_key);
        s.run();
        {
            Statement r(db_.get(), path_,
                        "SELECT rowid FROM runs WHERE session_id = ? AND run_key = ?");
            r.text(1, session_id).text(2, run_key);
            r.step();
            link_row(db_.get(), path_, kRuns, r.column_integer(0), session_id);
        }
        for (const auto& f : flags) {
            insert_flag(db_.get(), path_, session_id, run_key, f);
        }
        for (const auto& d : device_stats) {
            insert_device_stats(db_.get(), path_, session_id, run_key, d);
        }
        tx.commit();
    });
}

Result<std::size_t> Journal::discard_uncommitted_run(std::string_view session_id,
                                                     std::string_view run_key) {
    return guard([&]() -> std::size_t {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, run_key);
        if (!state) {
            return 0;
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state, prefix(path_) + describe_run(session_id, run_key) +
                                          " is committed; its readings are kept");
        }
        std::size_t deleted = 0;
        {
            // The readings' links stay in the chain as tombstones (their seq and hash).
            Statement s(db_.get(), path_,
                        "INSERT INTO chain_discarded (session_id, chain_seq, table_name, row_id, "
                        "chain_hash, discarded_at) SELECT session_id, chain_seq, 'readings', id, "
                        "chain_hash, ? FROM readings WHERE session_id = ? AND run_key = ? AND "
                        "chain_seq IS NOT NULL");
            s.text(1, utc_now()).text(2, session_id).text(3, run_key);
            s.run();
        }
        {
            Statement s(db_.get(), path_,
                        "DELETE FROM readings WHERE session_id = ? AND run_key = ?");
            s.text(1, session_id).text(2, run_key);
            s.run();
            deleted = static_cast<std::size_t>(sqlite3_changes64(db_.get()));
        }
        Statement s(db_.get(), path_, "DELETE FROM runs WHERE session_id = ? AND run_key = ?");
        s.text(1, session_id).text(2, run_key);
        s.run();
        tx.commit();
        return deleted;
    });
}

Result<std::vector<RunRecord>> Journal::runs(std::string_view session_id) const {
    return guard([&] { return select_runs(db_.get(), path_, session_id, false); });
}

Result<std::vector<RunRecord>> Journal::committed_runs(std::string_view session_id) const {
    return guard([&] { return select_runs(db_.get(), path_, session_id, true); });
}

Result<std::set<std::string>> Journal::committed_run_keys(std::string_view session_id) const {
    return guard([&] {
        std::set<std::string> keys;
        for (auto& r : select_runs(db_.get(), path_, session_id, true)) {
            keys.insert(std::move(r.run_key));
        }
        return keys;
    });
}

Result<std::vector<std::string>> Journal::uncommitted_run_keys(std::string_view session_id) const {
    return guard([&] {
        std::vector<std::string> keys;
        for (auto& r : select_runs(db_.get(), path_, session_id, false)) {
            if (r.state == RunState::started) {
                keys.push_back(std::move(r.run_key));
            }
        }
        return keys;
    });
}

Result<std::optional<std::size_t>> Journal::first_unfinished_run_index(
    std::string_view session_id, const std::vector<std::string>& plan_keys) const {
    auto keys = committed_run_keys(session_id);
    if (!keys) {
        return keys.error();
    }
    return first_unfinished_run(plan_keys, keys.value());
}

Result<std::vector<JournalReading>> Journal::readings(std::string_view session_id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT run_key, reading_index, trigger_id, station_time_s, host_time, item, "
                    "repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, gyro_counts, "
                    "gyro_deg, temperature_c, humidity_pct, flags FROM readings "
                    "WHERE session_id = ? ORDER BY reading_index");
        s.text(1, session_id);
        std::vector<JournalReading> out;
        while (s.step()) {
            JournalReading r;
            r.run_key = s.column_text(0);
            r.reading_index = s.column_integer(1);
            r.trigger_id = static_cast<std::uint32_t>(s.column_integer(2));
            r.station_time_s = s.column_opt_real(3);
            r.host_time = s.column_text(4);
            auto& x = r.reading;
            x.item = parse_item(s.column_text(5));
            if (const auto rep = s.column_opt_integer(6)) {
                x.repeat = static_cast<int>(*rep);
            }
            x.rate_deg_s = s.column_opt_real(7);
            if (!s.is_null(8)) {
                x.pointing = parse_pointing(s.column_text(8));
            }
            x.point_deg = s.column_opt_real(9);
            x.t_s = s.column_opt_real(10);
            x.table_deg = s.column_opt_real(11);
            x.gyro_counts = s.column_opt_real(12);
            x.gyro_deg = s.column_opt_real(13);
            r.temperature_c = s.column_opt_real(14);
            r.humidity_pct = s.column_opt_real(15);
            if (!s.is_null(16)) {
                const std::string text = s.column_text(16);
                std::string_view rest = text;
                while (!rest.empty()) {
                    const auto semi = rest.find(';');
                    x.flags.emplace_back(rest.substr(0, semi));
                    rest.remove_prefix(semi == std::string_view::npos ? rest.size() : semi + 1);
                }
            }
            x.row = SourceLocation{path_.string() + "#" + std::string{session_id},
                                   static_cast<int>(r.reading_index), 0};
            out.push_back(std::move(r));
        }
        return out;
    });
}

Result<void> Journal::append_flag(std::string_view session_id, const analysis::Flag& flag) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        insert_flag(db_.get(), path_, session_id, std::nullopt, flag);
        tx.commit();
    });
}

Result<std::vector<analysis::Flag>> Journal::flags(std::string_view session_id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT code, message FROM flags WHERE session_id = ? ORDER BY id");
        s.text(1, session_id);
        std::vector<analysis::Flag> out;
        while (s.step()) {
            out.push_back({s.column_text(0), s.column_text(1)});
        }
        return out;
    });
}

Result<std::vector<RunDeviceStats>> Journal::device_stats(std::string_view session_id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT run_key, role, device, requests, errors, timeouts, retries, "
                    "reconnects, frames_lost, frames_duplicate, frames_late, garbage, "
                    "bad_checksums, last_error FROM device_stats WHERE session_id = ? ORDER BY id");
        s.text(1, session_id);
        std::vector<RunDeviceStats> out;
        while (s.step()) {
            RunDeviceStats d;
            d.run_key = s.column_text(0);
            d.role = s.column_text(1);
            d.device = s.column_text(2);
            const auto count = [&](int c) {
                return static_cast<std::uint64_t>(s.column_integer(c));
            };
            d.stats.requests = count(3);
            d.stats.errors = count(4);
            d.stats.timeouts = count(5);
            d.stats.retries = count(6);
            d.stats.reconnects = count(7);
            d.stats.frames_lost = count(8);
            d.stats.frames_duplicate = count(9);
            d.stats.frames_late = count(10);
            d.stats.garbage = count(11);
            d.stats.bad_checksums = count(12);
            d.stats.last_error = s.column_text(13);
            out.push_back(std::move(d));
        }
        return out;
    });
}

Result<void> Journal::store_results(std::string_view session_id, std::string_view results_json) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Statement s(db_.get(), path_,
                    "INSERT OR REPLACE INTO results (session_id, results_json) VALUES (?, ?)");
        s.text(1, session_id).text(2, results_json);
        s.run();
        tx.commit();
    });
}

Result<std::optional<std::string>> Journal::results(std::string_view session_id) const {
    return guard([&]() -> std::optional<std::string> {
        Statement s(db_.get(), path_, "SELECT results_json FROM results WHERE session_id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            return std::nullopt;
        }
        return s.column_text(0);
    });
}

Result<void> Journal::store_certificate(std::string_view session_id,
                                        const std::vector<std::uint8_t>& pdf,
                                        std::string_view xml) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Statement s(db_.get(), path_,
                    "INSERT OR REPLACE INTO certificates (session_id, pdf, xml) VALUES (?, ?, ?)");
        s.text(1, session_id).blob(2, pdf).text(3, xml);
        s.run();
        tx.commit();
    });
}

Result<std::optional<std::vector<std::uint8_t>>> Journal::certificate(
    std::string_view session_id) const {
    return guard([&]() -> std::optional<std::vector<std::uint8_t>> {
        Statement s(db_.get(), path_, "SELECT pdf FROM certificates WHERE session_id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            return std::nullopt;
        }
        return s.column_blob(0);
    });
}

Result<std::optional<std::string>> Journal::certificate_xml(std::string_view session_id) const {
    return guard([&]() -> std::optional<std::string> {
        Statement s(db_.get(), path_, "SELECT xml FROM certificates WHERE session_id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            return std::nullopt;
        }
        return s.column_text(0);
    });
}

// --- the hash chain and the issued certificates (issue 12) ------------------------------------

std::string chain_bytes(std::string_view table,
                        const std::vector<std::pair<std::string, ChainValue>>& columns) {
    std::string out;
    const auto field = [&out](char tag, std::string_view bytes) {
        out += tag;
        out += std::to_string(bytes.size());
        out += ':';
        out += bytes;
    };
    field('T', table);
    for (const auto& [name, value] : columns) {
        field('T', name);
        field(value.tag, value.bytes);
    }
    return out;
}

std::string chain_link(std::string_view previous_hash, std::string_view bytes) {
    Sha256 h;
    h.update(previous_hash);
    h.update(bytes);
    return h.hex();
}

std::string_view to_string(ChainReport::Problem problem) {
    switch (problem) {
        case ChainReport::Problem::altered:
            return "altered";
        case ChainReport::Problem::removed:
            return "removed";
        case ChainReport::Problem::added:
            return "added";
        case ChainReport::Problem::head_mismatch:
            return "head mismatch";
    }
    return "?";
}

std::string ChainReport::describe() const {
    if (!first_bad) {
        return "journal chain of session " + session_id + ": " + std::to_string(rows) +
               " rows, intact";
    }
    const auto& b = *first_bad;
    std::string where =
        b.chain_seq ? (b.table == "sessions" && b.problem == Problem::head_mismatch ? "chain head "
                                                                                    : "chain ") +
                          std::to_string(*b.chain_seq)
                    : std::string{"no chain"};
    return b.table + " row " + b.key + " (" + where + "): " + std::string{to_string(b.problem)} +
           ": " + b.detail;
}

Result<Journal> Journal::open_read_only(const std::filesystem::path& path) {
    return guard([&]() -> Journal {
        sqlite3* raw = nullptr;
        const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
        std::unique_ptr<sqlite3, Closer> db(raw);
        if (rc != SQLITE_OK) {
            fail(Errc::io, prefix(path) + "cannot open for reading: " +
                               (raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
        }
        sqlite3_extended_result_codes(db.get(), 1);
        sqlite3_busy_timeout(db.get(), 5000);
        int version = 0;
        {
            Statement s(db.get(), path, "PRAGMA user_version");
            s.step();
            version = static_cast<int>(s.column_integer(0));
        }
        if (version != kSchemaVersion) {
            fail(Errc::not_supported,
                 prefix(path) + "schema version " + std::to_string(version) +
                     (version > kSchemaVersion
                          ? " is newer than this program's (" + std::to_string(kSchemaVersion) +
                                "); use a newer gyrocal"
                          : " is older than this program's (" + std::to_string(kSchemaVersion) +
                                "); it is migrated (and chained) when gyrocald opens it"));
        }
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0) {
            fail(Errc::io, prefix(path) + "cannot stat: " + std::strerror(errno));
        }
        Journal journal(path, std::move(db));
        journal.file_ = {static_cast<std::uint64_t>(st.st_dev),
                         static_cast<std::uint64_t>(st.st_ino)};
        return journal;
    });
}

namespace {

constexpr const char* kIssuedColumns =
    "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, replaces, "
    "correction, reason, pdf, xml";

IssuedCertificate read_issued(const Statement& s) {
    IssuedCertificate c;
    c.serial = s.column_integer(0);
    c.number = s.column_text(1);
    c.session_id = s.column_text(2);
    c.signatory = s.column_text(3);
    c.signatory_function = s.column_text(4);
    c.issued_by = s.column_text(5);
    c.issued_at = s.column_text(6);
    c.replaces = s.column_text(7);
    c.correction = s.column_text(8);
    c.reason = s.column_text(9);
    c.pdf = s.column_blob(10);
    c.xml = s.column_text(11);
    return c;
}

std::vector<IssuedCertificate> select_issued(sqlite3* db, const std::filesystem::path& path,
                                             std::string_view session_id) {
    Statement s(db, path,
                std::string{"SELECT "} + kIssuedColumns +
                    " FROM issued_certificates WHERE session_id = ? ORDER BY serial");
    s.text(1, session_id);
    std::vector<IssuedCertificate> out;
    while (s.step()) {
        out.push_back(read_issued(s));
    }
    return out;
}

}  // namespace

Result<std::int64_t> Journal::next_certificate_serial() const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT COALESCE(MAX(serial), 0) + 1 FROM issued_certificates");
        s.step();
        return s.column_integer(0);
    });
}

Result<IssuedCertificate> Journal::store_issued(const IssuedCertificate& c) {
    return guard([&] {
        const auto refuse = [&](const std::string& why) {
            fail(Errc::invalid_state,
                 prefix(path_) + "certificate " +
                     (c.number.empty() ? std::string{"(no number)"} : "'" + c.number + "'") +
                     " of session '" + c.session_id + "': " + why);
        };
        if (c.serial < 1) {
            refuse("serial " + std::to_string(c.serial) + " is not 1 or more");
        }
        if (c.number.empty()) {
            refuse("a certificate needs a number");
        }
        if (c.correction != "" && c.correction != "amendment" && c.correction != "substitution") {
            refuse("correction '" + c.correction + "' is none of amendment, substitution");
        }
        if (c.replaces.empty() != c.correction.empty()) {
            refuse(c.replaces.empty()
                       ? "a " + c.correction + " must name the certificate it replaces"
                       : "replacing '" + c.replaces +
                             "' needs a correction (amendment or substitution)");
        }
        if (!c.correction.empty() && c.reason.empty()) {
            refuse("a correction needs a reason");
        }
        Transaction tx(db_.get(), path_, &file_);
        const auto state = session_state(db_.get(), path_, c.session_id);
        if (!state) {
            fail(Errc::invalid_state, prefix(path_) + "no session '" + c.session_id + "'");
        }
        if (*state != SessionState::finished) {
            refuse("the session is " + std::string{to_string(*state)} +
                   "; only a finished session's certificate is issued");
        }
        {
            Statement s(db_.get(), path_,
                        "SELECT serial, number FROM issued_certificates WHERE serial = ? OR "
                        "number = ?");
            s.integer(1, c.serial).text(2, c.number);
            if (s.step()) {
                refuse(s.column_integer(0) == c.serial
                           ? "serial " + std::to_string(c.serial) + " is taken (by '" +
                                 s.column_text(1) + "')"
                           : "the number is taken (by serial " +
                                 std::to_string(s.column_integer(0)) + ")");
            }
        }
        if (!c.replaces.empty()) {
            Statement s(db_.get(), path_,
                        "SELECT session_id FROM issued_certificates WHERE number = ?");
            s.text(1, c.replaces);
            if (!s.step() || s.column_text(0) != c.session_id) {
                refuse("it replaces '" + c.replaces +
                       "', which is no certificate issued for this session");
            }
            Statement t(db_.get(), path_,
                        "SELECT number FROM issued_certificates WHERE replaces = ?");
            t.text(1, c.replaces);
            if (t.step()) {
                refuse("'" + c.replaces + "' is already replaced by '" + t.column_text(0) + "'");
            }
        }
        IssuedCertificate stored = c;
        if (stored.issued_at.empty()) {
            stored.issued_at = utc_now();
        }
        {
            Statement s(db_.get(), path_,
                        std::string{"INSERT INTO issued_certificates ("} + kIssuedColumns +
                            ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
            s.integer(1, stored.serial)
                .text(2, stored.number)
                .text(3, stored.session_id)
                .text(4, stored.signatory)
                .text(5, stored.signatory_function)
                .text(6, stored.issued_by)
                .text(7, stored.issued_at)
                .text(8, stored.replaces)
                .text(9, stored.correction)
                .text(10, stored.reason)
                .blob(11, stored.pdf)
                .text(12, stored.xml);
            s.run();
        }
        link_row(db_.get(), path_, kIssued, stored.serial, stored.session_id);
        const std::string reason =
            stored.correction.empty()
                ? "certificate " + stored.number + " issued by " + stored.issued_by
                : "certificate " + stored.number + " (" + stored.correction + " of " +
                      stored.replaces + ") issued by " + stored.issued_by + ": " + stored.reason;
        insert_event(db_.get(), path_, stored.session_id, EventKind::issue, reason, std::nullopt);
        tx.commit();
        return stored;
    });
}

Result<std::vector<IssuedCertificate>> Journal::issued(std::string_view session_id) const {
    return guard([&] { return select_issued(db_.get(), path_, session_id); });
}

Result<std::optional<IssuedCertificate>> Journal::current_issued(
    std::string_view session_id) const {
    return guard([&]() -> std::optional<IssuedCertificate> {
        auto all = select_issued(db_.get(), path_, session_id);
        std::set<std::string> replaced;
        for (const auto& c : all) {
            if (!c.replaces.empty()) {
                replaced.insert(c.replaces);
            }
        }
        for (auto it = all.rbegin(); it != all.rend(); ++it) {
            if (replaced.count(it->number) == 0) {
                return std::move(*it);
            }
        }
        return std::nullopt;
    });
}

namespace {

// BEGIN … ROLLBACK around reads: in WAL mode every read inside sees one snapshot, so rows a
// session thread links meanwhile (on its own connection) cannot make a consistent chain look
// broken.
class ReadSnapshot {
  public:
    ReadSnapshot(sqlite3* db, const std::filesystem::path& path) : db_(db) {
        exec(db, path, "BEGIN");
    }
    ReadSnapshot(const ReadSnapshot&) = delete;
    ReadSnapshot& operator=(const ReadSnapshot&) = delete;
    ~ReadSnapshot() { sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr); }

  private:
    sqlite3* db_;
};

// One link as stored: a row of a chained table, or the tombstone of a discarded reading.
struct StoredLink {
    std::int64_t seq = 0;
    std::string table;
    std::int64_t rowid = 0;
    std::string key;
    std::optional<std::string> hash;   // null when the row has no hash
    std::optional<std::string> bytes;  // nullopt for a tombstone
};

}  // namespace

Result<ChainReport> Journal::verify(std::string_view session_id) const {
    return guard([&] {
        sqlite3* db = db_.get();
        const ReadSnapshot snapshot(db, path_);
        ChainReport report;
        report.session_id = std::string{session_id};
        const std::string session_key = "'" + std::string{session_id} + "'";
        std::string genesis;
        std::int64_t head_seq = 0;
        std::string head_hash;
        {
            Statement s(db, path_,
                        "SELECT chain_genesis, chain_head_seq, chain_head_hash FROM sessions "
                        "WHERE id = ?");
            s.text(1, session_id);
            if (!s.step()) {
                fail(Errc::invalid_state,
                     prefix(path_) + "no session '" + std::string{session_id} + "'");
            }
            genesis = s.column_text(0);
            head_seq = s.column_integer(1);
            head_hash = s.column_text(2);
        }
        const auto bad = [&](std::string table, std::int64_t rowid, std::string key,
                             std::optional<std::int64_t> seq, ChainReport::Problem problem,
                             std::string detail, std::int64_t missing = 0) {
            report.first_bad = ChainReport::BadRow{std::move(table), rowid,   std::move(key),   seq,
                                                   problem,          missing, std::move(detail)};
            return report;
        };
        if (session_genesis(db, path_, session_id) != genesis) {
            return bad("sessions", 0, session_key, 0, ChainReport::Problem::altered,
                       "its identity (files, snapshots, instrument, customer, laboratory) no "
                       "longer matches the start of its chain");
        }

        std::vector<StoredLink> links;
        std::optional<StoredLink> unlinked;
        for (const auto& t : kChainTables) {
            const auto names = split_columns(t.columns);
            Statement s(db, path_,
                        std::string{"SELECT rowid, "} + t.key + ", chain_seq, chain_hash, " +
                            (std::string_view{t.name} == "runs" ? "state = 'committed'" : "1") +
                            ", " + t.columns + " FROM " + t.name + " WHERE session_id = ?");
            s.text(1, session_id);
            while (s.step()) {
                StoredLink l;
                l.table = t.name;
                l.rowid = s.column_integer(0);
                l.key = s.column_text(1);
                if (!s.is_null(3)) {
                    l.hash = s.column_text(3);
                }
                l.bytes = row_bytes(t.name, names, s, 5);
                if (s.is_null(2)) {
                    // A run is linked when it is committed; a started one has no link yet.
                    if (s.column_integer(4) != 0 && !unlinked) {
                        unlinked = std::move(l);
                    }
                    continue;
                }
                l.seq = s.column_integer(2);
                links.push_back(std::move(l));
            }
        }
        {
            Statement s(db, path_,
                        "SELECT chain_seq, table_name, row_id, chain_hash FROM chain_discarded "
                        "WHERE session_id = ?");
            s.text(1, session_id);
            while (s.step()) {
                StoredLink l;
                l.seq = s.column_integer(0);
                l.table = s.column_text(1);
                l.rowid = s.column_integer(2);
                l.key = std::to_string(l.rowid);
                l.hash = s.column_text(3);
                links.push_back(std::move(l));
            }
        }
        std::stable_sort(links.begin(), links.end(),
                         [](const StoredLink& a, const StoredLink& b) { return a.seq < b.seq; });

        std::string previous = genesis;
        std::int64_t expected = 1;
        const auto matches = [&](const StoredLink& l) {
            return l.hash && (!l.bytes || chain_link(previous, *l.bytes) == *l.hash);
        };
        for (std::size_t i = 0; i < links.size();) {
            const StoredLink& l = links[i];
            if (l.seq < expected) {
                return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::added,
                           l.seq < 1 ? "chain " + std::to_string(l.seq) + " is no link number"
                                     : "a second row with chain " + std::to_string(l.seq));
            }
            if (l.seq > expected) {
                const std::int64_t last_missing = l.seq - 1;
                return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::removed,
                           (last_missing == expected
                                ? "chain " + std::to_string(expected) + " before it is missing"
                                : "chains " + std::to_string(expected) + " to " +
                                      std::to_string(last_missing) + " before it are missing"),
                           expected);
            }
            if (l.seq > head_seq) {
                return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::added,
                           "chain " + std::to_string(l.seq) +
                               " is beyond the session's head (chain " + std::to_string(head_seq) +
                               ")");
            }
            // Rows sharing this seq: the one that links is kept, any other was added.
            std::size_t end = i + 1;
            while (end < links.size() && links[end].seq == l.seq) {
                ++end;
            }
            std::size_t good = end;
            for (std::size_t k = i; k < end && good == end; ++k) {
                if (matches(links[k])) {
                    good = k;
                }
            }
            if (good == end) {
                return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::altered,
                           l.hash ? "its content no longer matches its hash" : "it has no hash");
            }
            if (end - i > 1) {
                const StoredLink& other = links[good == i ? i + 1 : i];
                return bad(other.table, other.rowid, other.key, other.seq,
                           ChainReport::Problem::added,
                           "a second row with chain " + std::to_string(other.seq));
            }
            if (!links[good].bytes) {
                ++report.discarded;
            }
            previous = *links[good].hash;
            ++expected;
            ++report.rows;
            i = end;
        }
        if (unlinked) {
            return bad(unlinked->table, unlinked->rowid, unlinked->key, std::nullopt,
                       ChainReport::Problem::added, "it has no link in the chain");
        }
        const std::int64_t last = expected - 1;
        if (last != head_seq || previous != head_hash) {
            return bad("sessions", 0, session_key, head_seq, ChainReport::Problem::head_mismatch,
                       last < head_seq
                           ? "the session's head is chain " + std::to_string(head_seq) +
                                 " but its rows end at chain " + std::to_string(last) +
                                 " (the rows after it were removed)"
                           : "the session's head hash is not chain " + std::to_string(last) + "'s",
                       head_seq);
        }
        return report;
    });
}

}  // namespace gyrocal::journal
