#include "queries.hpp"

#include <set>
#include <utility>
#include <vector>

#include "chain.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal {

using namespace detail;

// The names of the enums as the tables store them (the CHECKs of schema.cpp).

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

namespace detail {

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

}  // namespace detail

namespace {

analysis::Item parse_item(std::string_view text) {
    if (text == "K") {
        return analysis::Item::K;
    }
    if (text == "Bs") {
        return analysis::Item::Bs;
    }
    return analysis::Item::E;
}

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

// --- the Journal's reads ----------------------------------------------------------------------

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

Result<SessionPage> Journal::find_sessions(const SessionQuery& query) const {
    return guard([&] {
        // instr() rather than LIKE, so a serial's '%' or '_' is a character, not a wildcard.
        Statement s(db_.get(), path_,
                    "SELECT id, state, procedure_file, instrument_model, instrument_serial, "
                    "operator, created_at, updated_at, station_file, customer_name FROM sessions "
                    "WHERE (?1 IS NULL OR state = ?1) "
                    "AND (?2 IS NULL OR instr(lower(instrument_serial), lower(?2)) > 0) "
                    "AND (?3 IS NULL OR instr(lower(customer_name), lower(?3)) > 0) "
                    "AND (?4 IS NULL OR substr(created_at, 1, 10) = ?4) "
                    "ORDER BY created_at DESC, id DESC");
        s.opt_text(1, query.state)
            .opt_text(2, query.instrument_serial)
            .opt_text(3, query.customer)
            .opt_text(4, query.date);
        SessionPage page;
        while (s.step()) {
            // The station is the file's stem, which SQL cannot take apart portably.
            const std::string station_file = s.column_text(8);
            if (query.station &&
                std::filesystem::path(station_file).stem().string() != *query.station) {
                continue;
            }
            const std::size_t n = page.total++;
            if (n < query.offset || n >= query.offset + query.limit) {
                continue;
            }
            SessionSummary m;
            m.id = s.column_text(0);
            m.state = parse_session_state(s.column_text(1)).value_or(SessionState::broken);
            m.procedure_file = s.column_text(2);
            m.instrument_model = s.column_text(3);
            m.instrument_serial = s.column_text(4);
            m.operator_name = s.column_text(5);
            m.created_at = s.column_text(6);
            m.updated_at = s.column_text(7);
            m.station_file = station_file;
            m.customer_name = s.column_text(9);
            page.sessions.push_back(std::move(m));
        }
        return page;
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

Result<std::int64_t> Journal::next_certificate_serial() const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT COALESCE(MAX(serial), 0) + 1 FROM issued_certificates");
        s.step();
        return s.column_integer(0);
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

}  // namespace gyrocal::journal
