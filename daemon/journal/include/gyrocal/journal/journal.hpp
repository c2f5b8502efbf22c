#pragma once
// The session journal (DESIGN "Sessions, persistence, resume"): one SQLite file, in WAL mode
// with synchronous=FULL, that holds every session, its events, its runs, every reading, the
// results and the certificate. A reading is durable when commit_reading() returns (one
// transaction per reading), so a runner that has been told "committed" may move on.
//
// Resume: runs are the checkpoint unit. A run is `started` by begin_run() and `committed` by
// commit_run() once all its readings are in. After a crash the resumer
//   1. discards the readings of each started-but-not-committed run (discard_uncommitted_run),
//   2. restarts the first run of the plan whose key is not committed
//      (first_unfinished_run_index),
// so no committed reading is lost and none is stored twice (UNIQUE(session_id, reading_index)).
//
// Errors are values (Result<T>): Errc::io for a file SQLite cannot open or read, or a failed
// statement; Errc::not_supported for a schema newer than this program's; Errc::invalid_state
// for a request that does not fit the journal's contents (unknown session, duplicate reading,
// a run committed twice, a transition out of a final state).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/journal/latency_histogram.hpp"
#include "gyrocal/journal/station_key.hpp"

struct sqlite3;

namespace gyrocal::journal {

// PRAGMA user_version of the schema this program writes.
// 1: release 0.1; 2 adds run end times, flags, conditions; 3 adds each run's device statistics;
// 4 adds the hash chain per session, the issued certificates and the session's customer,
// laboratory, overrides and language; 5 makes a discarded row's tombstone a link of the chain;
// 6 signs every chain head with the station's key (chain_heads, station_keys); 7 adds the static
// records' chained chunks (issue 27).
inline constexpr int kSchemaVersion = 7;

enum class SessionState { created, running, paused, suspended, finished, aborted, broken };
std::string_view to_string(SessionState state);
std::optional<SessionState> parse_session_state(std::string_view text);
// finished, aborted and broken: a session in one of these never changes state again.
bool is_final(SessionState state);

enum class EventKind {
    start,
    step,
    pause,
    suspend,
    resume,
    fault,
    prompt,
    confirm,
    abort,
    finish,
    broken,
    override,   // a rule overridden at start; the reason says which and why
    issue,      // a certificate issued (store_issued)
    reanalyse,  // the results recomputed from the journal's readings
};
std::string_view to_string(EventKind kind);
std::optional<EventKind> parse_event_kind(std::string_view text);

enum class RunState { started, committed };
std::string_view to_string(RunState state);

// One file the procedure's compile read at start, as read (issue 30 item 10): `name` is its
// path relative to the top file's folder (the top file's own name first), so the procedure
// compiles again from the journal alone wherever the procedures folder is, or after its files
// changed or went. Their texts, concatenated in the plan's order, are the chained
// procedure_snapshot; a compile from them is checked against procedure_sha256.
struct ProcedureFile {
    std::string name;
    std::string sha256;
    std::string text;
};

struct SessionRecord {
    std::string id;
    SessionState state = SessionState::created;
    std::string station_file;
    std::string station_sha256;
    std::string station_snapshot;  // the station config's text as it was at start
    std::string procedure_file;
    std::string procedure_sha256;
    std::string procedure_snapshot;
    std::string instrument_model;
    std::string instrument_serial;
    std::string operator_name;
    bool unattended = false;
    std::string instrument_manufacturer;
    std::string customer_name;
    std::string customer_address;
    std::string laboratory_file;
    std::string laboratory_snapshot;  // the laboratory file's text as it was at start
    std::string overrides;            // the override reason given at start; empty for none
    std::string language = "zh-en";   // the certificate's languages
    std::string created_at;           // UTC, ISO 8601; filled in by create_session when empty
    std::string updated_at;
    std::string state_reason;   // why the session entered its current state; may be empty
    std::string broken_reason;  // set when the state is broken
    // Written by create_session beside the row (table procedure_files); session() leaves it
    // empty, procedure_files() reads it. Empty for a session started before it was kept.
    std::vector<ProcedureFile> procedure_files;
};

struct Event {
    std::int64_t id = 0;  // assigned by the journal
    std::string session_id;
    std::int64_t seq = 0;  // 1, 2, 3, … per session; assigned by the journal
    EventKind kind = EventKind::step;
    std::string reason;
    std::optional<double> station_time_s;
    std::string wall_time;  // UTC, ISO 8601; filled in by append_event when empty
};

struct RunRecord {
    std::string run_key;
    std::int64_t run_index = 0;
    RunState state = RunState::started;
    std::string started_at;
    std::string committed_at;                  // empty while started
    std::optional<double> end_station_time_s;  // the station clock when it was committed
};

// What one device did during one committed run (issue 10: requests, retries, timeouts,
// reconnects, lost frames and the last error, per device, per run): the counts are the run's
// own (the difference over the run; operations between runs count in the next run), the last
// error is the device's last one if it changed during the run, else empty. Latencies are not
// kept per run.
struct RunDeviceStats {
    std::string run_key;
    std::string role;    // turntable, gyro, trigger, environment
    std::string device;  // the device's name
    drivers::DeviceStats stats;
};

// A reading as journalled: the raw reading plus where and when it was taken.
struct JournalReading {
    std::string run_key;
    std::int64_t reading_index = 0;  // position in the session's plan; unique per session
    std::uint32_t trigger_id = 0;
    std::optional<double> station_time_s;
    std::string host_time;  // UTC, ISO 8601; filled in by commit_reading when empty
    analysis::RawReading reading;
    std::optional<double> temperature_c;  // the laboratory with the reading (clause 6.2)
    std::optional<double> humidity_pct;
};

// A chunk of a static record as journalled (issue 27 item 1; runner::StaticChunk): one row of
// static_chunks, a link of the session's chain, durable when commit_static_chunk returns.
struct StaticChunkRecord {
    std::string run_key;
    std::int64_t record = 0;
    std::int64_t segment = 0;
    std::int64_t chunk = 0;
    std::int64_t first_sample = 0;
    double rate_hz = 0.0;
    std::optional<double> t0_s;
    std::vector<std::int64_t> counts;
    std::string host_time;  // UTC, ISO 8601; filled in by commit_static_chunk when empty
};

// One gap-free segment of a static record, its chunks joined: t_s = i / rate_hz.
struct StaticSegment {
    std::int64_t record = 0;
    std::int64_t segment = 0;
    double rate_hz = 0.0;
    std::optional<double> t0_s;
    std::vector<std::int64_t> counts;
};
// The segments of `chunks` (as static_chunks returns them), joined where each chunk starts at
// the sample the one before ended (a chunk that does not is refused: Errc::invalid_state).
Result<std::vector<StaticSegment>> join_static_chunks(const std::vector<StaticChunkRecord>& chunks);
// The longest segment of record `record` (the first of equal ones); nullopt when it has none.
std::optional<StaticSegment> longest_segment(const std::vector<StaticSegment>& segments,
                                             std::int64_t record = 0);
// static.csv: `t_s,gyro_counts`, one line a sample, t_s = i / rate_hz from the segment's start.
// Rows [from, from + count) of it, the header line only with row 0, so pages concatenated in
// order are the whole file.
std::string static_csv(const StaticSegment& segment, std::size_t from = 0,
                       std::size_t count = static_cast<std::size_t>(-1));

struct SessionSummary {
    std::string id;
    SessionState state = SessionState::created;
    std::string procedure_file;
    std::string instrument_model;
    std::string instrument_serial;
    std::string operator_name;
    std::string created_at;
    std::string updated_at;
    std::string station_file;
    std::string customer_name;  // filled by find_sessions (the past sessions' filter shows it)
};

// The past sessions' query (issue 25 item 4): every filter given must hold; text filters match
// anywhere in the field, ignoring ASCII case; `date` is the UTC creation date, YYYY-MM-DD;
// `station` the station file's stem, as `list` names it.
struct SessionQuery {
    std::optional<std::string> state;  // the journal's state word
    std::optional<std::string> station;
    std::optional<std::string> instrument_serial;
    std::optional<std::string> customer;
    std::optional<std::string> date;
    std::size_t offset = 0;
    std::size_t limit = 50;
};

// One page of a SessionQuery, newest first, and how many sessions match in all.
struct SessionPage {
    std::vector<SessionSummary> sessions;
    std::size_t total = 0;
};

// A certificate as issued (ISO/IEC 17025 7.8.8): the laboratory's number, who signed it and who
// asked for it, and, for a correction, which certificate it replaces and why. Kept for ever: a
// corrected certificate is replaced, never deleted.
struct IssuedCertificate {
    std::int64_t serial = 0;  // 1, 2, 3… across the whole journal (next_certificate_serial)
    std::string number;       // the laboratory's number, made by the caller from serial; unique
    std::string session_id;
    std::string signatory;
    std::string signatory_function;
    std::string issued_by;   // who asked for it (the client's user/operator)
    std::string issued_at;   // UTC ISO 8601; filled in by store_issued when empty
    std::string replaces;    // the number it replaces; empty for an original
    std::string correction;  // "", "amendment", "substitution"
    std::string reason;      // why (required for a correction)
    std::vector<std::uint8_t> pdf;
    std::string xml;  // the DCC; may be empty
};

// What Journal::verify found on a session's hash chain (docs/daemon.md "The journal's chain"). Each
// observation row (events, readings, committed runs, flags, device_stats, issued_certificates)
// is one link: chain_seq 1, 2, 3… per session and chain_hash = SHA-256 hex of the previous
// link's hash and the row's canonical bytes (chain_bytes); link 0 is the session's identity.
// A row discarded on resume (the readings of a run never committed) keeps its place: its
// tombstone in chain_discarded holds its seq, hash and canonical bytes, and is itself a link,
// made when the row was discarded, whose hash covers all that and the reason (issue 30 item 1).
// So a row deleted behind the journal's back, with or without a tombstone made up for it, is
// named (removed, its table and seq), and every discard of an intact chain is listed.
struct ChainReport {
    enum class Problem {
        altered,        // the row's content no longer matches its hash
        removed,        // a gap: chain `missing_seq` is not there before this row
        added,          // a row without a valid link, a duplicate seq, or a seq beyond the head
        head_mismatch,  // the session's head names a link the rows do not end with
        signature,      // a signed head whose signature fails, or that is not the chain's head
    };
    struct BadRow {
        std::string table;       // "readings", …; "sessions" for link 0 and the head
        std::int64_t rowid = 0;  // SQLite's rowid (= id, or serial for issued_certificates)
        std::string key;         // how the row is named: "143", "'r0'" (a run), "'S1'" (a session)
        std::optional<std::int64_t> chain_seq;  // nullopt for a row without a link
        Problem problem = Problem::altered;
        std::int64_t missing_seq = 0;  // removed: the first seq missing; head_mismatch: the head's
        std::string detail;            // what is wrong, in words
    };
    // A row discarded by the journal, accepted by its tombstone.
    struct Discard {
        std::string table;  // "readings"
        std::int64_t rowid = 0;
        std::int64_t chain_seq = 0;      // the place it keeps in the chain
        std::int64_t tombstone_seq = 0;  // its tombstone's own link
        std::string reason;
        bool content_kept = true;  // false when discarded under schema 4 (its bytes were not kept)
    };
    std::string session_id;
    std::int64_t rows = 0;          // links verified (not counting link 0), tombstones included
    std::int64_t discarded = 0;     // places of discarded rows, accepted by their tombstone
    std::vector<Discard> discards;  // those rows, by chain_seq
    std::optional<BadRow> first_bad;
    // Signed heads (schema 6, issue 30 item 2): how many were checked, the first one's seq
    // (nullopt: no head is signed, the chain is intact but unsigned), the keys that signed them
    // (fingerprints, in the order first used) and which key was trusted: the one given out of
    // band (trusted_given) or each head's as the journal records it.
    std::int64_t signed_heads = 0;
    std::optional<std::int64_t> signed_from;
    std::vector<std::string> signing_keys;
    bool trusted_given = false;

    bool ok() const { return !first_bad.has_value(); }
    // One line for an operator: "journal chain of session S: N rows, intact", with
    // "; 2 discarded: readings row 4 (chain 3), readings row 5 (chain 5)" when rows were
    // discarded, or "readings row 143 (chain 151): altered: its content no longer matches its
    // hash".
    std::string describe() const;
};
std::string_view to_string(ChainReport::Problem problem);

// The canonical bytes of one row, as chained: the table name then, per column, its name and its
// value, each a field `<tag><length>:<bytes>`, the tag T text, I integer (decimal), R real (the
// shortest decimal that reads back the same, std::to_chars), B blob, N null (length 0), the
// length the byte count in decimal. `columns` pairs each column's name with its value.
struct ChainValue {
    char tag = 'N';  // T, I, R, B or N
    std::string bytes;
};
std::string chain_bytes(std::string_view table,
                        const std::vector<std::pair<std::string, ChainValue>>& columns);
// SHA-256 hex of `previous_hash` (64 hex digits) followed by `bytes`.
std::string chain_link(std::string_view previous_hash, std::string_view bytes);

// The index in `plan_keys` (the plan's run keys, in order) of the first run whose key is not
// in `committed`; nullopt when every run is committed.
std::optional<std::size_t> first_unfinished_run(const std::vector<std::string>& plan_keys,
                                                const std::set<std::string>& committed);

// UTC now, "2024-05-01T12:34:56.789Z".
std::string utc_now();

// Which file a journal opened (st_dev, st_ino), to tell it from whatever its path names later.
struct JournalFileId {
    std::uint64_t dev = 0;
    std::uint64_t ino = 0;
};

class Journal {
  public:
    // Opens (creating if need be) the journal at `path`: WAL, synchronous=FULL,
    // foreign_keys=ON, a busy timeout; creates the schema on first open. Refuses a file whose
    // schema is newer than kSchemaVersion, a file that is not a readable SQLite database, and
    // one it could open only for reading (read-only, immutable, or in a read-only folder).
    static Result<Journal> open(const std::filesystem::path& path);
    // Opens an existing journal for reading only (gyrocal verify --journal): no schema is made
    // or migrated (a journal of another version is refused, Errc::not_supported) and every write
    // fails.
    static Result<Journal> open_read_only(const std::filesystem::path& path);

    Journal(Journal&&) noexcept;
    Journal& operator=(Journal&&) noexcept;
    Journal(const Journal&) = delete;
    Journal& operator=(const Journal&) = delete;
    ~Journal();

    const std::filesystem::path& path() const { return path_; }

    // Whether the path still names the file this journal opened, with a link, writable. A
    // journal deleted (`rm journal.sqlite*`) or replaced under a running daemon would take
    // every later commit into an unlinked inode, lost at the next start; so every write checks
    // this first and fails (Errc::io, with the reason) instead, and the daemon checks it every
    // few seconds.
    Result<void> check_file() const;

    // Every write transaction committed in this process so far, by any Journal (each session
    // opens its own connection): the process-wide commit_latency_histogram(), so one call on
    // the daemon's journal covers the sessions' commits too. Any thread.
    LatencyHistogram::Snapshot commit_latency() const;

    // PRAGMA values as the connection reports them (for checks and tests).
    Result<std::string> journal_mode() const;
    Result<int> synchronous() const;  // 2 = FULL
    Result<int> schema_version() const;
    // The journal's identity (issue 30 item 9): a random UUID drawn when the file is first
    // opened for writing and kept in it, so the daemon can tell a journal it kept from a new
    // empty one at the same path.
    Result<std::string> identity() const;

    // Sessions.
    Result<void> create_session(const SessionRecord& record);
    Result<SessionRecord> session(std::string_view id) const;
    // The files of its procedure as create_session stored them, top file first; empty when
    // none were (a session started before issue 30, or a journal without the table).
    Result<std::vector<ProcedureFile>> procedure_files(std::string_view id) const;
    Result<std::vector<SessionSummary>> list_sessions() const;
    // The sessions `query` matches, newest first, one page of them (issue 25 item 4).
    Result<SessionPage> find_sessions(const SessionQuery& query) const;
    // Sessions left running, paused or suspended: those a restarted daemon must resume.
    Result<std::vector<SessionRecord>> unfinished_sessions() const;
    // Refuses to leave a final state (finished, aborted, broken).
    Result<void> set_state(std::string_view id, SessionState state, std::string_view reason);
    // State broken with its reason, and a `broken` event, in one transaction.
    Result<void> mark_broken(std::string_view id, std::string_view reason);
    // A broken or finished session whose results and draft were made again from its record
    // (the reanalyse verb, issue 30 item 4): finished, with a reanalyse event, in one
    // transaction. Refused for any other state.
    Result<void> mark_reanalysed(std::string_view id, std::string_view reason);

    // Events: seq and id are assigned; returns the event as stored.
    Result<Event> append_event(std::string_view session_id, EventKind kind, std::string_view reason,
                               std::optional<double> station_time_s = std::nullopt);
    Result<std::vector<Event>> events(std::string_view session_id) const;

    // Runs. begin_run refuses a key already started or committed (discard it first).
    Result<void> begin_run(std::string_view session_id, std::string_view run_key,
                           std::int64_t run_index);
    // Durable before it returns. Refuses a run that is not started, or already committed, and a
    // reading_index the session already holds.
    Result<void> commit_reading(std::string_view session_id, const JournalReading& reading);
    // Marks a started run committed, with the station time it ended at and the flags raised
    // during it, atomically (a discarded run's flags are never stored).
    // With the devices' statistics over the run, in the same transaction.
    Result<void> commit_run(std::string_view session_id, std::string_view run_key,
                            std::optional<double> end_station_time_s = std::nullopt,
                            std::span<const analysis::Flag> flags = {},
                            std::span<const RunDeviceStats> device_stats = {});
    // Every committed run's device statistics, by run then in the order stored.
    Result<std::vector<RunDeviceStats>> device_stats(std::string_view session_id) const;
    // A flag raised between runs.
    Result<void> append_flag(std::string_view session_id, const analysis::Flag& flag);
    // Every stored flag, in the order raised.
    Result<std::vector<analysis::Flag>> flags(std::string_view session_id) const;
    // Deletes a started-but-not-committed run and its readings in one transaction; returns the
    // number of readings deleted. Each reading keeps its place in the chain as a tombstone, a
    // link whose hash covers the reading and `reason` (empty: the run was interrupted before its
    // commit and is redone whole). Refuses a committed run; an unknown run deletes nothing.
    Result<std::size_t> discard_uncommitted_run(std::string_view session_id,
                                                std::string_view run_key,
                                                std::string_view reason = {});
    Result<std::vector<RunRecord>> runs(std::string_view session_id) const;  // by run_index
    Result<std::vector<RunRecord>> committed_runs(std::string_view session_id) const;
    Result<std::set<std::string>> committed_run_keys(std::string_view session_id) const;
    Result<std::vector<std::string>> uncommitted_run_keys(std::string_view session_id) const;
    // first_unfinished_run(plan_keys, committed_run_keys(session_id)).
    Result<std::optional<std::size_t>> first_unfinished_run_index(
        std::string_view session_id, const std::vector<std::string>& plan_keys) const;

    // Readings, by reading_index.
    Result<std::vector<JournalReading>> readings(std::string_view session_id) const;

    // Static records (issue 27): a chunk, chained, in one transaction; refuses a session that
    // is not running, a run not begun, and a (record, segment, chunk) the session holds. The
    // chunks, by record, segment and chunk.
    Result<void> commit_static_chunk(std::string_view session_id, const StaticChunkRecord& chunk);
    Result<std::vector<StaticChunkRecord>> static_chunks(std::string_view session_id) const;

    // Results (JSON text) and certificate (PDF bytes); storing again replaces.
    Result<void> store_results(std::string_view session_id, std::string_view results_json);
    Result<std::optional<std::string>> results(std::string_view session_id) const;
    // The draft's PDF and its DCC (certificate.xml; empty when none was made).
    Result<void> store_certificate(std::string_view session_id,
                                   const std::vector<std::uint8_t>& pdf, std::string_view xml = {});
    Result<std::optional<std::vector<std::uint8_t>>> certificate(std::string_view session_id) const;
    Result<std::optional<std::string>> certificate_xml(std::string_view session_id) const;

    // Issued certificates (17025 7.8.8). max(serial) + 1 over the journal, 1 for none.
    Result<std::int64_t> next_certificate_serial() const;
    // Stores `c` (serial from next_certificate_serial) and an `issue` event ("certificate N
    // issued by S" / "certificate N (amendment of M) issued by S: reason", S its issued_by) in
    // one transaction, both chained; returns it as stored. Errc::invalid_state when the serial
    // or the number is taken (a race: the caller retries), when `replaces` names no issued
    // certificate of the session or one already replaced, when a correction lacks its kind or
    // reason, and when the session is not finished.
    Result<IssuedCertificate> store_issued(const IssuedCertificate& c);
    Result<std::vector<IssuedCertificate>> issued(std::string_view session_id) const;  // by serial
    // The latest (by serial) that no other replaces; nullopt when none was issued.
    Result<std::optional<IssuedCertificate>> current_issued(std::string_view session_id) const;

    // Recomputes the session's hash chain; Errc::invalid_state for an unknown session.
    // With `trusted` (gyrocal verify --public-key), every signed head must be that key's: a head
    // the journal records as another key's is named; without it, each head's recorded key.
    Result<ChainReport> verify(std::string_view session_id,
                               const std::optional<PublicKey>& trusted = std::nullopt) const;

  private:
    struct Closer {
        void operator()(sqlite3* db) const;
    };
    Journal(std::filesystem::path path, std::unique_ptr<sqlite3, Closer> db);

    std::filesystem::path path_;
    std::unique_ptr<sqlite3, Closer> db_;
    JournalFileId file_;
};

}  // namespace gyrocal::journal
