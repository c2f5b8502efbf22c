// One journal into PostgreSQL (archiver.hpp): Archiver::pass and the copy of a session in one
// transaction with its high-water mark.

#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <array>
#include <charconv>
#include <map>
#include <utility>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/archive/archiver.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/station/station.hpp"
#include "journal_source.hpp"
#include "pg_errors.hpp"
#include "tables.hpp"

namespace gyrocal::archive {

namespace detail {

Query::Query(sqlite3* db, const std::string& sql) : db_(db) {
    sqlite3_stmt* raw = nullptr;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &raw, nullptr) != SQLITE_OK) {
        throw JournalError(std::string{"cannot read: "} + sqlite3_errmsg(db));
    }
    stmt_.reset(raw);
}

Query& Query::text(int i, std::string_view value) {
    sqlite3_bind_text(stmt_.get(), i, value.data(), static_cast<int>(value.size()),
                      SQLITE_TRANSIENT);
    return *this;
}

Query& Query::integer(int i, std::int64_t value) {
    sqlite3_bind_int64(stmt_.get(), i, value);
    return *this;
}

bool Query::step() {
    const int rc = sqlite3_step(stmt_.get());
    if (rc == SQLITE_ROW) {
        return true;
    }
    if (rc == SQLITE_DONE) {
        return false;
    }
    throw JournalError(std::string{"cannot read: "} + sqlite3_errmsg(db_));
}

std::string Query::text_at(int c) const {
    const auto* p = sqlite3_column_text(stmt_.get(), c);
    const int n = sqlite3_column_bytes(stmt_.get(), c);
    return p == nullptr
               ? std::string{}
               : std::string{reinterpret_cast<const char*>(p), static_cast<std::size_t>(n)};
}

std::optional<std::string> Query::pg_value(int c) const {
    switch (sqlite3_column_type(stmt_.get(), c)) {
        case SQLITE_INTEGER:
            return std::to_string(sqlite3_column_int64(stmt_.get(), c));
        case SQLITE_FLOAT: {
            std::array<char, 64> buf{};
            const auto end = std::to_chars(buf.data(), buf.data() + buf.size(),
                                           sqlite3_column_double(stmt_.get(), c));
            return std::string{buf.data(), end.ptr};
        }
        case SQLITE_TEXT:
            return text_at(c);
        case SQLITE_BLOB: {
            static constexpr char kHex[] = "0123456789abcdef";
            const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_.get(), c));
            const auto n = static_cast<std::size_t>(sqlite3_column_bytes(stmt_.get(), c));
            std::string out = "\\x";
            out.reserve(2 + 2 * n);
            for (std::size_t i = 0; i < n; ++i) {
                out += kHex[p[i] >> 4U];
                out += kHex[p[i] & 0x0fU];
            }
            return out;
        }
        default:
            return std::nullopt;
    }
}

bool has_table(sqlite3* db, std::string_view name) {
    Query q(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
    q.text(1, name);
    return q.step();
}

}  // namespace detail

using detail::JournalError;
using detail::Query;

namespace {

// A file: URI of `path` for sqlite3_open_v2 (RFC 3986 percent-encoding of what a path may hold
// that a URI may not).
std::string file_uri(const std::string& path, const char* query) {
    static constexpr char kHex[] = "0123456789ABCDEF";
    std::string out = "file:";
    for (const char ch : path) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '%' || c == '?' || c == '#' || c <= ' ' || c >= 0x7f) {
            out += '%';
            out += kHex[c >> 4U];
            out += kHex[c & 0x0fU];
        } else {
            out += static_cast<char>(c);
        }
    }
    return out + "?" + query;
}

}  // namespace

void Archiver::Follower::open(bool as_immutable) {
    sqlite3* raw = nullptr;
    const std::string uri =
        file_uri(source.path.string(), as_immutable ? "immutable=1" : "mode=ro");
    const int rc =
        sqlite3_open_v2(uri.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    db.reset(raw);
    if (rc != SQLITE_OK) {
        const std::string why = raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
        close();
        throw JournalError("cannot open for reading: " + why);
    }
    sqlite3_busy_timeout(db.get(), 5000);
    immutable = as_immutable;
    data_version = -1;
}

bool Archiver::Follower::changed() {
    struct stat st {};
    if (::stat(source.path.c_str(), &st) != 0) {
        close();
        throw JournalError("not found");
    }
    struct stat wal_st {};
    const bool wal = ::stat((source.path.string() + "-wal").c_str(), &wal_st) == 0;
    if (!db || st.st_dev != dev || st.st_ino != ino || (immutable && wal)) {
        // First look, the path names another file now (a journal replaced), or the daemon is
        // back (its -wal is there): read it anew.
        open(false);
        dev = st.st_dev;
        ino = st.st_ino;
    }
    if (!immutable) {
        try {
            // PRAGMA data_version moves when another connection (the daemon's) commits: a
            // journal that did not move is not read at all.
            Query q(db.get(), "PRAGMA data_version");
            const std::int64_t version = q.step() ? q.integer_at(0) : -1;
            const bool moved = version != data_version || dirty;
            data_version = version;
            return moved;
        } catch (const JournalError&) {
            if (wal) {
                throw;
            }
            // The daemon is stopped (it removed its -wal and -shm) and this user may not make
            // them in the journal's folder (the unit's ReadOnlyPaths=): with no writer there is
            // nothing to coordinate with, so the file is read as it stands, until a -wal is back.
            open(true);
            mtime_ns = -1;
        }
    }
    const std::int64_t mtime =
        static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
    const bool moved = mtime != mtime_ns || dirty;
    mtime_ns = mtime;
    return moved;
}

namespace {

using detail::kTables;
using detail::Scope;
using detail::TableSpec;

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

const TableSpec& table(std::string_view name) {
    for (const auto& t : kTables) {
        if (t.name == name) {
            return t;
        }
    }
    throw std::logic_error("no table " + std::string{name});
}

enum class OnConflict { nothing, update };

// The INSERT of `rows` rows of `t` into PostgreSQL: $1 and $2 the station and the journal, then
// each row's columns.
std::string insert_sql(const TableSpec& t, OnConflict mode, std::size_t rows) {
    const auto cols = split_columns(t.columns);
    const auto keys = split_columns(t.key);
    std::string sql = "INSERT INTO " + std::string{t.name} + " (station_id, journal_id";
    for (const auto& c : cols) {
        sql += ", " + c;
    }
    sql += ") VALUES ";
    std::size_t param = 3;
    for (std::size_t r = 0; r < rows; ++r) {
        sql += r == 0 ? "($1, $2" : ", ($1, $2";
        for (std::size_t i = 0; i < cols.size(); ++i) {
            sql += ", $" + std::to_string(param++);
        }
        sql += ")";
    }
    sql += " ON CONFLICT (station_id, journal_id, " + std::string{t.key} + ") DO ";
    if (mode == OnConflict::nothing) {
        return sql + "NOTHING";
    }
    std::string set;
    for (const auto& c : cols) {
        if (std::find(keys.begin(), keys.end(), c) == keys.end()) {
            set += (set.empty() ? "" : ", ") + c + " = EXCLUDED." + c;
        }
    }
    return sql + "UPDATE SET " + set;
}

// Rows a statement carries: a session's 249 readings in two round trips, not 249.
constexpr std::size_t kBatchRows = 128;

// The INSERT of one full batch (or of one row), prepared once per connection under its name.
std::string prepared_insert(pqxx::connection& pg, const TableSpec& t, OnConflict mode,
                            std::size_t rows = 1) {
    const std::string name = "ins_" + std::string{t.name} +
                             (mode == OnConflict::update ? "_u" : "_n") + std::to_string(rows);
    pg.prepare(name, insert_sql(t, mode, rows));  // the same definition again is no error
    return name;
}

// The session a pass copies: its id, its head and what its non-chained parts look like.
struct SessionMark {
    std::string id;
    std::int64_t head = 0;
    std::string signature;
};

// Whatever the journal changes without moving the chain: the state, the runs begun, the
// results and the draft stored, the heads signed.
constexpr const char* kSignatureSql =
    "SELECT s.id, s.chain_head_seq, s.state || '|' || s.updated_at || '|' || s.chain_head_seq || "
    "'|' || s.chain_head_hash || '|' || (SELECT count(*) || ':' || count(chain_seq) FROM runs u "
    "WHERE u.session_id = s.id) || '|' || (SELECT count(*) FROM chain_heads h WHERE "
    "h.session_id = s.id) || '|' || COALESCE((SELECT length(results_json) FROM results r WHERE "
    "r.session_id = s.id), -1) || '|' || COALESCE((SELECT length(pdf) || ':' || length(xml) FROM "
    "certificates c WHERE c.session_id = s.id), '-') FROM sessions s";

class SessionCopy {
  public:
    SessionCopy(pqxx::connection& pg, pqxx::work& w, sqlite3* db, const std::string& station,
                const std::string& journal)
        : pg_(pg), w_(w), db_(db), station_(station), journal_(journal) {}

    // Copies the rows of `t` that `where` (binding `session`, then `from` when it is given)
    // picks; returns how many.
    std::int64_t rows(const TableSpec& t, const std::string& where, const std::string& session,
                      std::optional<std::int64_t> from, OnConflict mode) {
        Query q(db_, "SELECT " + std::string{t.columns} + " FROM " + std::string{t.name} +
                         " WHERE " + where);
        q.text(1, session);
        if (from) {
            q.integer(2, *from);
        }
        std::int64_t n = 0;
        std::size_t batched = 0;
        std::vector<std::optional<std::string>> values{station_, journal_};
        const auto flush = [&] {
            if (batched == 0) {
                return;
            }
            std::vector<const char*> params;
            params.reserve(values.size());
            for (const auto& v : values) {
                params.push_back(v ? v->c_str() : nullptr);
            }
            if (batched == kBatchRows) {
                w_.exec_prepared(prepared_insert(pg_, t, mode, kBatchRows),
                                 pqxx::prepare::make_dynamic_params(params));
            } else {
                w_.exec_params(insert_sql(t, mode, batched),
                               pqxx::prepare::make_dynamic_params(params));
            }
            values.resize(2);
            batched = 0;
        };
        while (q.step()) {
            for (int c = 0; c < q.columns(); ++c) {
                values.push_back(q.pg_value(c));
            }
            ++batched;
            ++n;
            if (batched == kBatchRows) {
                flush();
            }
        }
        flush();
        return n;
    }

  private:
    pqxx::connection& pg_;
    pqxx::work& w_;
    sqlite3* db_;
    const std::string& station_;
    const std::string& journal_;
};

// The standards the session's station file states (its snapshot), and its station.id; nullopt
// when the snapshot does not parse (then the session is copied without standards).
std::optional<station::Station> parse_snapshot(sqlite3* db, const std::string& session,
                                               spdlog::logger& log) {
    Query q(db, "SELECT station_snapshot, station_file FROM sessions WHERE id = ?");
    q.text(1, session);
    if (!q.step()) {
        return std::nullopt;
    }
    try {
        return station::parse_station(q.text_at(0), q.text_at(1));
    } catch (const InputError& e) {
        log.warn(
            "session {}: its station snapshot does not parse ({}); copied without its "
            "standards",
            session, e.summary());
        return std::nullopt;
    }
}

// station.id of the station file as the session snapshotted it (the station model checks it is
// a string and keeps the document); empty when the file states none.
std::string snapshot_station_id(const station::Station& s) {
    const YAML::Node id = s.root["station"]["id"];
    return id && id.IsScalar() ? id.Scalar() : std::string{};
}

void copy_standards(pqxx::work& w, const station::Station& s, const std::string& station,
                    const std::string& journal, const std::string& session) {
    for (const auto& d : s.standards) {
        w.exec_params0(
            "INSERT INTO standards (station_id, journal_id, session_id, role, manufacturer, "
            "model, serial, certificate, calibrated_by, due) VALUES ($1, $2, $3, $4, $5, $6, $7, "
            "$8, $9, $10::date) ON CONFLICT DO NOTHING",
            station, journal, session, d.role, d.manufacturer, d.model, d.serial, d.certificate,
            d.calibrated_by, d.due.empty() ? nullptr : d.due.c_str());
    }
    w.exec_params0(
        "UPDATE stations SET name = $2, location = $3 WHERE station_id = $1 AND (name, location) "
        "IS DISTINCT FROM ($2, $3)",
        station, s.name, s.location);
}

}  // namespace

Archiver::Archiver(ArchiveConfig config, std::shared_ptr<spdlog::logger> log)
    : config_(std::move(config)), log_(std::move(log)) {
    for (const auto& j : config_.journals) {
        auto f = std::make_unique<Follower>();
        f->source = j;
        followers_.push_back(std::move(f));
    }
}

Archiver::~Archiver() = default;

void Archiver::mark_all_dirty() {
    for (auto& f : followers_) {
        f->dirty = true;
    }
}

namespace {

// One session, in one PostgreSQL transaction with its high-water mark; inside the journal's
// read snapshot. Returns the rows written.
std::int64_t copy_session(pqxx::connection& pg, sqlite3* db, const std::string& station,
                          const std::string& journal, const SessionMark& mark,
                          std::optional<std::int64_t> archived, spdlog::logger& log) {
    pqxx::work w(pg);
    SessionCopy copy(pg, w, db, station, journal);
    const std::string& id = mark.id;
    std::int64_t n = copy.rows(table("sessions"), "id = ?", id, std::nullopt, OnConflict::update);
    if (!archived) {
        // New here: the files of its procedure and the standards of its station, both fixed
        // when the session was created.
        if (detail::has_table(db, "procedure_files")) {
            n += copy.rows(table("procedure_files"), "session_id = ?", id, std::nullopt,
                           OnConflict::nothing);
        }
        if (const auto s = parse_snapshot(db, id, log)) {
            copy_standards(w, *s, station, journal, id);
        }
    }
    const std::int64_t from = archived.value_or(0);
    for (const auto& t : kTables) {
        switch (t.scope) {
            case Scope::chained:
                n += copy.rows(t, "session_id = ? AND chain_seq > ? ORDER BY chain_seq", id, from,
                               OnConflict::nothing);
                break;
            case Scope::mutable_:
                if (t.name == "runs") {
                    // A run discarded on resume is deleted from the journal (its readings keep
                    // their places as tombstones): the copy's runs are the journal's, anew.
                    w.exec_params0(
                        "DELETE FROM runs WHERE station_id = $1 AND journal_id = $2 "
                        "AND session_id = $3",
                        station, journal, id);
                }
                n += copy.rows(t, "session_id = ?", id, std::nullopt, OnConflict::update);
                break;
            case Scope::heads:
                n +=
                    copy.rows(t, "session_id = ? AND head_seq >= ?", id, from, OnConflict::nothing);
                break;
            default:
                break;
        }
    }
    // A discarded row (a reading of a run redone) is gone from the journal, its place held by
    // the tombstone just copied: the copy drops it too, so it holds what the journal holds.
    {
        Query q(db,
                "SELECT table_name, discarded_seq FROM chain_discarded WHERE session_id = ? AND "
                "chain_seq > ?");
        q.text(1, id).integer(2, from);
        while (q.step()) {
            const std::string name = q.text_at(0);
            const TableSpec& t = table(name);  // a journal's own name; never from elsewhere
            if (t.scope == Scope::chained) {
                w.exec_params0("DELETE FROM " + std::string{t.name} +
                                   " WHERE station_id = $1 AND journal_id = $2 AND session_id = "
                                   "$3 AND chain_seq = $4",
                               station, journal, id, q.integer_at(1));
            }
        }
    }
    w.exec_params0(
        "UPDATE sessions SET archived_seq = $4, archived_signature = $5 WHERE station_id = $1 AND "
        "journal_id = $2 AND id = $3",
        station, journal, id, mark.head, mark.signature);
    if (!archived) {
        // Copied at last (archive.yaml put right): a refusal of it under any name is over.
        w.exec_params0("DELETE FROM refused_sessions WHERE journal_id = $1 AND session_id = $2",
                       journal, id);
    }
    w.commit();
    return n;
}

// The station's and the journal's rows, and the keys that sign the journal's heads: what a
// session's rows refer to (their foreign keys), in one transaction before its copy.
void register_journal_rows(pqxx::connection& pg, sqlite3* db, const std::string& station,
                           const std::string& journal, const std::string& path) {
    pqxx::work w(pg);
    w.exec_params0("INSERT INTO stations (station_id) VALUES ($1) ON CONFLICT DO NOTHING", station);
    w.exec_params0(
        "INSERT INTO journals (station_id, journal_id, path, schema_version, last_copied_at) "
        "VALUES ($1, $2, $3, $4, now()) ON CONFLICT (station_id, journal_id) DO UPDATE SET path "
        "= EXCLUDED.path, schema_version = EXCLUDED.schema_version, last_copied_at = now()",
        station, journal, path, journal::kSchemaVersion);
    const TableSpec& t = table("station_keys");
    const std::string name = prepared_insert(pg, t, OnConflict::nothing);
    Query k(db, "SELECT " + std::string{t.columns} + " FROM station_keys");
    while (k.step()) {
        std::array<std::optional<std::string>, 3> v{k.pg_value(0), k.pg_value(1), k.pg_value(2)};
        w.exec_prepared(name, station, journal, v[0] ? v[0]->c_str() : nullptr,
                        v[1] ? v[1]->c_str() : nullptr, v[2] ? v[2]->c_str() : nullptr);
    }
    w.commit();
}

// A refused session's one row (migration 003): who, where, why; a refusal seen again moves
// last_refused_at and keeps first_refused_at.
void record_refusal(pqxx::connection& pg, const std::string& station, const std::string& journal,
                    const std::string& session, const std::string& path, const std::string& stated,
                    const std::string& reason) {
    pqxx::work w(pg);
    w.exec_params0(
        "INSERT INTO refused_sessions (station_id, journal_id, session_id, journal_path, "
        "stated_station, reason) VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT (station_id, "
        "journal_id, session_id) DO UPDATE SET journal_path = EXCLUDED.journal_path, "
        "stated_station = EXCLUDED.stated_station, reason = EXCLUDED.reason, last_refused_at = "
        "now()",
        station, journal, session, path, stated, reason);
    w.commit();
}

std::vector<SessionMark> session_marks(sqlite3* db, const std::string* only) {
    Query q(db, std::string{kSignatureSql} +
                    (only ? " WHERE s.id = ?" : " ORDER BY s.created_at, s.id"));
    if (only) {
        q.text(1, *only);
    }
    std::vector<SessionMark> out;
    while (q.step()) {
        out.push_back({q.text_at(0), q.integer_at(1), q.text_at(2)});
    }
    return out;
}

// A read snapshot of the journal for as long as it lives.
class ReadSnapshot {
  public:
    explicit ReadSnapshot(sqlite3* db) : db_(db) {
        if (sqlite3_exec(db_, "BEGIN", nullptr, nullptr, nullptr) != SQLITE_OK) {
            throw JournalError(std::string{"cannot begin a read: "} + sqlite3_errmsg(db_));
        }
    }
    ~ReadSnapshot() { sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr); }
    ReadSnapshot(const ReadSnapshot&) = delete;
    ReadSnapshot& operator=(const ReadSnapshot&) = delete;

  private:
    sqlite3* db_;
};

}  // namespace

PassResult Archiver::pass(pqxx::connection& pg) {
    PassResult result;
    for (auto& fp : followers_) {
        Follower& f = *fp;
        const std::string& station = f.source.station;
        const std::string where =
            "journal " + f.source.path.string() + " (station " + station + ")";
        try {
            if (!f.changed()) {
                continue;
            }
            f.dirty = true;  // until this pass has copied all of it
            std::string journal_id;
            std::vector<SessionMark> marks;
            {
                const ReadSnapshot snapshot(f.db.get());
                {
                    Query q(f.db.get(), "PRAGMA user_version");
                    const std::int64_t version = q.step() ? q.integer_at(0) : 0;
                    if (version != journal::kSchemaVersion) {
                        throw JournalError("schema version " + std::to_string(version) +
                                           ", not this program's " +
                                           std::to_string(journal::kSchemaVersion) +
                                           " (gyrocald migrates it when it opens it)");
                    }
                }
                if (!detail::has_table(f.db.get(), "journal_identity")) {
                    throw JournalError("has no identity yet (gyrocald has not opened it)");
                }
                Query q(f.db.get(), "SELECT uuid FROM journal_identity");
                if (!q.step()) {
                    throw JournalError("has no identity yet (gyrocald has not opened it)");
                }
                journal_id = q.text_at(0);
                marks = session_marks(f.db.get(), nullptr);
            }
            // The station's and the journal's rows are written with the first session this pass
            // copies, not before: a journal whose sessions are all refused leaves no row under
            // the name archive.yaml gave it (only refused_sessions says why, migration 003).
            bool registered = false;
            const auto register_journal = [&] {
                if (registered) {
                    return;
                }
                register_journal_rows(pg, f.db.get(), station, journal_id, f.source.path.string());
                registered = true;
            };
            std::map<std::string, std::pair<std::int64_t, std::string>> archived;
            {
                pqxx::read_transaction r(pg);
                for (const auto& row : r.exec_params(
                         "SELECT id, archived_seq, archived_signature FROM sessions WHERE "
                         "station_id = $1 AND journal_id = $2",
                         station, journal_id)) {
                    archived[row[0].c_str()] = {row[1].as<std::int64_t>(), row[2].c_str()};
                }
            }
            bool complete = true;
            for (const auto& m : marks) {
                const auto found = archived.find(m.id);
                if (found != archived.end() && found->second.second == m.signature) {
                    continue;
                }
                if (f.refused.count(m.id) != 0) {
                    complete = false;  // --once says so in its exit code, every time
                    continue;
                }
                try {
                    const ReadSnapshot snapshot(f.db.get());
                    // Read again inside the session's own snapshot: the daemon may have moved it.
                    const auto now = session_marks(f.db.get(), &m.id);
                    if (now.empty()) {
                        continue;
                    }
                    std::optional<std::int64_t> from;
                    if (found != archived.end()) {
                        from = found->second.first;
                    } else if (const auto s = parse_snapshot(f.db.get(), m.id, *log_);
                               s && !snapshot_station_id(*s).empty() &&
                               snapshot_station_id(*s) != station) {
                        // Two stations never share rows: a journal listed under the wrong
                        // station is refused, not filed under it.
                        const std::string stated = snapshot_station_id(*s);
                        const std::string reason = "session " + m.id + " was made on station '" +
                                                   stated + "', not '" + station +
                                                   "': not copied (check archive.yaml's journals)";
                        record_refusal(pg, station, journal_id, m.id, f.source.path.string(),
                                       stated, reason);
                        log_->error(
                            "{}: {}; recorded in refused_sessions (gyrocal records "
                            "refused)",
                            where, reason);
                        f.refused.insert(m.id);
                        complete = false;
                        continue;
                    }
                    register_journal();
                    const std::int64_t n =
                        copy_session(pg, f.db.get(), station, journal_id, now.front(), from, *log_);
                    ++result.sessions_copied;
                    result.rows_copied += n;
                    log_->debug("{}: session {}: {} rows copied, chain to {}", where, m.id, n,
                                now.front().head);
                } catch (const pqxx::failure& e) {
                    if (connection_lost(e, pg)) {
                        throw;
                    }
                    complete = false;
                    log_->error("{}: session {}: not copied: {}", where, m.id, e.what());
                }
            }
            f.dirty = !complete;
            result.complete = result.complete && complete;
            if (!f.last_problem.empty()) {
                log_->info("{}: readable again", where);
                f.last_problem.clear();
            }
        } catch (const JournalError& e) {
            result.complete = false;
            f.dirty = true;
            if (f.last_problem != e.what()) {
                log_->warn("{}: {}; tried again at each pass", where, e.what());
                f.last_problem = e.what();
            }
        }
    }
    return result;
}

}  // namespace gyrocal::archive
