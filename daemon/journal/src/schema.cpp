#include "schema.hpp"

#include <algorithm>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "chain.hpp"
#include "signing.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal::detail {

namespace {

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
// Version 5 (issue 30 item 1): a discarded row keeps its place in the chain as a tombstone
// that is a link of its own. Schema 4's chain_discarded held only the place's seq and hash (in
// its chain_seq and chain_hash), so deleting any row and writing those two there left the chain
// "intact". The table is rebuilt: discarded_seq and discarded_hash are the place, discarded_bytes
// the row's canonical bytes (NULL for the rows schema 4 discarded: they were not kept), reason
// why, and chain_seq, chain_hash the tombstone's own link. Journal::open then links each older
// tombstone at the head of its session's chain, in the order of the places.
constexpr const char* kMigrationV5 = R"sql(
CREATE TABLE chain_discarded_v5 (
    id              INTEGER PRIMARY KEY,
    session_id      TEXT NOT NULL REFERENCES sessions (id),
    table_name      TEXT NOT NULL,
    row_id          INTEGER NOT NULL,
    discarded_seq   INTEGER NOT NULL,
    discarded_hash  TEXT NOT NULL,
    discarded_bytes BLOB,
    reason          TEXT NOT NULL,
    discarded_at    TEXT NOT NULL,
    chain_seq       INTEGER,
    chain_hash      TEXT,
    UNIQUE (session_id, discarded_seq)
);
INSERT INTO chain_discarded_v5 (session_id, table_name, row_id, discarded_seq, discarded_hash,
                                reason, discarded_at)
    SELECT session_id, table_name, row_id, chain_seq, chain_hash,
           'discarded under schema 4 (its run was not committed); its content was not kept',
           discarded_at
    FROM chain_discarded ORDER BY session_id, chain_seq;
DROP TABLE chain_discarded;
ALTER TABLE chain_discarded_v5 RENAME TO chain_discarded;
CREATE INDEX chain_discarded_by_session ON chain_discarded (session_id, id);
)sql";
// Version 6 (issue 30 item 2): every chain head the journal commits is signed with the
// station's Ed25519 key (kept outside the journal); the signature is stored beside the head it
// signs, and the public key once, so verify needs the journal alone and names the key each head
// was signed with (a laboratory that rotates its key keeps verifying older heads). Journal::open
// then signs each session's head as it stands, when a key is installed: the links before it were
// committed unsigned, and verify says so.
constexpr const char* kMigrationV6 = R"sql(
CREATE TABLE station_keys (
    fingerprint TEXT PRIMARY KEY NOT NULL,  -- SHA-256 hex of the raw public key
    public_key  BLOB NOT NULL,              -- the raw Ed25519 public key, 32 bytes
    recorded_at TEXT NOT NULL
);
CREATE TABLE chain_heads (
    session_id      TEXT NOT NULL REFERENCES sessions (id),
    head_seq        INTEGER NOT NULL,
    head_hash       TEXT NOT NULL,
    key_fingerprint TEXT NOT NULL,
    signature       BLOB NOT NULL,  -- Ed25519 over head_message(session_id, head_seq, head_hash)
    signed_at       TEXT NOT NULL,
    PRIMARY KEY (session_id, head_seq)
);
)sql";
static_assert(kSchemaVersion >= 6, "add the migration to the new version");
// Version 7 (issue 27 item 1): the static records' chunks, chained. Written as its own block after
// 6 (`signing`'s); `counts` is the chunk's samples as little-endian int64, the cumulative gyro
// counts since the run's zero, `samples` of them 1/rate_hz apart from t0_s. No foreign key to
// runs: a run redone after a crash is discarded and begun again, and the chunks it committed
// stay (a resumed record is a new segment, runner.hpp StaticChunk).
constexpr const char* kMigrationV7 = R"sql(
CREATE TABLE static_chunks (
    id           INTEGER PRIMARY KEY,
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    run_key      TEXT NOT NULL,
    record       INTEGER NOT NULL CHECK (record >= 0),
    segment      INTEGER NOT NULL CHECK (segment >= 0),
    chunk        INTEGER NOT NULL CHECK (chunk >= 0),
    first_sample INTEGER NOT NULL CHECK (first_sample >= 0),
    samples      INTEGER NOT NULL CHECK (samples >= 1),
    rate_hz      REAL NOT NULL CHECK (rate_hz > 0),
    t0_s         REAL,
    counts       BLOB NOT NULL,
    host_time    TEXT NOT NULL,
    chain_seq    INTEGER,
    chain_hash   TEXT,
    UNIQUE (session_id, record, segment, chunk)
);
PRAGMA user_version = 7;
)sql";
static_assert(kSchemaVersion == 7, "add the migration to the new version");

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

// The migration to 5 links the tombstones schema 4 left, each at the head of its session's
// chain, in the order of the places they hold.
void link_old_tombstones(sqlite3* db, const std::filesystem::path& path) {
    std::vector<std::pair<std::int64_t, std::string>> tombstones;  // id, session_id
    {
        Statement s(db, path,
                    "SELECT id, session_id FROM chain_discarded ORDER BY session_id, "
                    "discarded_seq");
        while (s.step()) {
            tombstones.emplace_back(s.column_integer(0), s.column_text(1));
        }
    }
    for (const auto& [id, session] : tombstones) {
        link_row(db, path, kTombstones, id, session);
    }
}

// The migration to 6 signs each session's head as it stands (at the commit of the migration,
// when a station key is installed).
void sign_every_head(sqlite3* db, const std::filesystem::path& path) {
    Statement s(db, path, "SELECT id FROM sessions");
    while (s.step()) {
        note_head_moved(db, s.column_text(0));
    }
}

}  // namespace

void create_or_migrate(sqlite3* db, const std::filesystem::path& path) {
    // In one transaction; another process may have done it since the version was read.
    Transaction tx(db, path);
    int current = user_version(db, path);
    if (current == 0) {
        exec(db, path, kSchemaV1);
        current = 1;
    }
    if (current == 1) {
        exec(db, path, kMigrationV2);
        current = 2;
    }
    if (current == 2) {
        exec(db, path, kMigrationV3);
        current = 3;
    }
    if (current == 3) {
        exec(db, path, kMigrationV4);
        chain_old_rows(db, path);
        exec(db, path, "PRAGMA user_version = 4");
        current = 4;
    }
    if (current == 4) {
        exec(db, path, kMigrationV5);
        link_old_tombstones(db, path);
        exec(db, path, "PRAGMA user_version = 5");
        current = 5;
    }
    if (current == 5) {
        exec(db, path, kMigrationV6);
        sign_every_head(db, path);
        exec(db, path, "PRAGMA user_version = 6");
        current = 6;
    }
    if (current == 6) {
        exec(db, path, kMigrationV7);
        current = 7;
    }
    tx.commit();
}

}  // namespace gyrocal::journal::detail
