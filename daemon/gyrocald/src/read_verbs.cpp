// The read verbs (docs/control-api.md "Control API"): status, list, show, results, certificate,
// verify, over the journal and the live sessions; they change nothing.

#include <sstream>

#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/base64.hpp"
#include "gyrocal/control/reply.hpp"
#include "gyrocal/session/device_stats.hpp"
#include "gyrocal/session/record_outputs.hpp"
#include "verbs.hpp"

namespace gyrocal::daemon {

using control::ErrorCode;
using control::Json;

std::string status_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                        const Json& id, const control::StatusRequest& r) {
    if (r.session) {
        if (const session::Session* live = sessions.find(*r.session)) {
            return control::encode_ok(id, {{"session", live->status()}});
        }
        auto rec = journal.session(*r.session);
        if (!rec) {
            return control::encode_error(id, ErrorCode::not_found,
                                         "no session '" + *r.session + "'");
        }
        // A session that is not live: what the journal knows.
        const auto& x = rec.value();
        auto readings = journal.readings(x.id);
        std::string why =
            x.state == journal::SessionState::broken ? x.broken_reason : x.state_reason;
        const auto state = sessions.shown_state(x.id, x.state, &why);
        Json s{{"id", x.id},
               {"station", std::filesystem::path(x.station_file).stem().string()},
               {"procedure", x.procedure_file},
               {"state", journal::to_string(state)},
               {"reason", why},
               {"operator", x.operator_name},
               {"instrument", {{"model", x.instrument_model}, {"serial", x.instrument_serial}}},
               {"unattended", x.unattended},
               {"step", ""},
               {"run", {{"index", nullptr}, {"key", nullptr}, {"count", nullptr}}},
               {"progress_pct", state == journal::SessionState::finished ? 100.0 : 0.0},
               {"eta_s", 0.0},
               {"elapsed_s", nullptr},
               {"readings",
                {{"committed", readings ? readings.value().size() : 0}, {"total", nullptr}}},
               {"last_readings", Json::array()},
               {"suspenders", Json::array()},
               {"prompt", nullptr},
               {"pause_requested", false},
               {"devices", Json::array()},  // no devices outside a live session
               {"environment", nullptr}};
        return control::encode_ok(id, {{"session", s}});
    }
    Json all = Json::array();
    for (const auto& [sid, s] : sessions.live()) {
        all.push_back(s->status());
    }
    return control::encode_ok(id, {{"sessions", all}});
}

namespace {

Json summary_json(const journal::SessionSummary& s, const SessionRegistry& sessions) {
    // A live session's own state, as `status` shows it: `waiting` at a prompt (issue 24.3),
    // which the journal does not keep.
    const session::Session* live = sessions.find(s.id);
    const std::string state =
        live != nullptr ? live->shown_state()
                        : std::string{journal::to_string(sessions.shown_state(s.id, s.state))};
    return {{"id", s.id},
            {"state", state},
            {"station", std::filesystem::path(s.station_file).stem().string()},
            {"procedure", s.procedure_file},
            {"instrument_model", s.instrument_model},
            {"instrument_serial", s.instrument_serial},
            {"operator", s.operator_name},
            {"created_at", s.created_at},
            {"updated_at", s.updated_at}};
}

}  // namespace

std::string list_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                      const std::vector<StationInfo>& stations, const Json& id,
                      const control::ListRequest& r) {
    Json shown = Json::array();
    for (const auto& st : stations) {
        std::optional<std::string> current;
        for (const auto& [sid, s] : sessions.live()) {
            if (s->station() == st.name) {
                current = sid;
            }
        }
        shown.push_back({{"name", st.name},
                         {"file", st.file.string()},
                         {"online", st.online},
                         {"reason", st.reason},
                         {"session", current ? Json(*current) : Json(nullptr)}});
    }
    Json journalled = Json::array();
    if (r.query()) {
        // The past sessions (issue 25 item 4): one page, newest first, filtered in the journal.
        journal::SessionQuery q{r.state, r.station, r.instrument_serial, r.customer, r.date};
        q.offset = static_cast<std::size_t>(r.offset.value_or(0));
        q.limit = static_cast<std::size_t>(r.limit.value_or(50));
        auto page = journal.find_sessions(q);
        if (!page) {
            return control::encode_error(id, ErrorCode::internal, page.error().describe());
        }
        for (const auto& s : page.value().sessions) {
            Json j = summary_json(s, sessions);
            j["customer"] = s.customer_name;
            journalled.push_back(std::move(j));
        }
        return control::encode_ok(id, {{"stations", shown},
                                       {"sessions", journalled},
                                       {"total", page.value().total},
                                       {"offset", q.offset},
                                       {"limit", q.limit}});
    }
    auto all = journal.list_sessions();
    if (!all) {
        return control::encode_error(id, ErrorCode::internal, all.error().describe());
    }
    for (const auto& s : all.value()) {
        journalled.push_back(summary_json(s, sessions));
    }
    return control::encode_ok(id, {{"stations", shown}, {"sessions", journalled}});
}

std::string show_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                      const Json& id, const std::string& session) {
    auto rec = journal.session(session);
    if (!rec) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    const auto& x = rec.value();
    std::string shown_reason = x.state_reason;
    const auto state = sessions.shown_state(x.id, x.state, &shown_reason);
    Json events = Json::array();
    if (auto ev = journal.events(session)) {
        for (const auto& e : ev.value()) {
            events.push_back(
                {{"seq", e.seq},
                 {"kind", journal::to_string(e.kind)},
                 {"reason", e.reason},
                 {"station_time_s", e.station_time_s ? Json(*e.station_time_s) : Json(nullptr)},
                 {"wall_time", e.wall_time}});
        }
    }
    std::size_t committed = 0;
    if (auto runs = journal.committed_runs(session)) {
        committed = runs.value().size();
    }
    std::optional<std::size_t> total;
    if (const session::Session* live = sessions.find(session)) {
        total = live->status()["run"]["count"].get<std::size_t>();
    }
    auto readings = journal.readings(session);
    // The overrides given at start, and every certificate issued (17025 7.8.8: who, when, and
    // what a correction replaces and why).
    Json overrides = Json::array();
    for (const auto& o : session::parse_overrides(x.overrides)) {
        overrides.push_back({{"what", o.what}, {"reason", o.reason}, {"by", o.by}});
    }
    Json certificates = Json::array();
    if (auto issued = journal.issued(session)) {
        for (const auto& c : issued.value()) {
            certificates.push_back({{"number", c.number},
                                    {"serial", c.serial},
                                    {"signatory", c.signatory},
                                    {"issued_by", c.issued_by},
                                    {"issued_at", c.issued_at},
                                    {"replaces", c.replaces},
                                    {"correction", c.correction},
                                    {"reason", c.reason}});
        }
    }
    // The devices over the committed runs: their totals, and the runs in which a device did
    // more than answer (an error, a retry, a timeout, a reconnect, a lost or damaged frame).
    Json devices = Json::array();
    Json troubled = Json::array();
    if (auto stats = journal.device_stats(session)) {
        devices = session::stats_totals(stats.value());
        for (const auto& r : stats.value()) {
            const auto& st = r.stats;
            if (st.errors + st.timeouts + st.retries + st.reconnects + st.frames_lost +
                        st.frames_duplicate + st.frames_late + st.garbage + st.bad_checksums >
                    0 ||
                !st.last_error.empty()) {
                Json j{{"run_key", r.run_key}, {"role", r.role}, {"device", r.device}};
                j.update(session::stats_json(st, false));
                troubled.push_back(std::move(j));
            }
        }
    }
    return control::encode_ok(
        id, {{"session",
              {{"id", x.id},
               {"state", journal::to_string(state)},
               {"reason", shown_reason},
               {"station", std::filesystem::path(x.station_file).stem().string()},
               {"station_file", x.station_file},
               {"station_sha256", x.station_sha256},
               {"procedure_file", x.procedure_file},
               {"procedure_sha256", x.procedure_sha256},
               {"instrument_model", x.instrument_model},
               {"instrument_serial", x.instrument_serial},
               {"operator", x.operator_name},
               {"unattended", x.unattended},
               {"created_at", x.created_at},
               {"updated_at", x.updated_at},
               {"broken_reason", x.broken_reason},
               {"manufacturer", x.instrument_manufacturer},
               {"customer", x.customer_name},
               {"customer_address", x.customer_address},
               {"laboratory_file", x.laboratory_file},
               {"language", x.language},
               {"overrides", overrides}}},
             {"certificates", certificates},
             {"events", events},
             {"runs", {{"committed", committed}, {"total", total ? Json(*total) : Json(nullptr)}}},
             {"readings", readings ? readings.value().size() : 0},
             {"devices", devices},
             {"device_runs", troubled}});
}

std::string results_verb(const journal::Journal& journal, const Json& id,
                         const control::ResultsRequest& request) {
    const std::string& session = request.session;
    if (!journal.session(session)) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    auto res = journal.results(session);
    auto readings = journal.readings(session);
    if (!res || !readings) {
        return control::encode_error(id, ErrorCode::internal,
                                     (!res ? res.error() : readings.error()).describe());
    }
    std::vector<analysis::RawReading> raw;
    for (const auto& r : readings.value()) {
        raw.push_back(r.reading);
    }
    const Json parsed = res.value() ? Json::parse(*res.value()) : Json(nullptr);
    // The same first line as the raw.csv of `gyrocal run` (session::make_outputs).
    std::ostringstream csv;
    csv << "# gyrocal raw readings: session " << session;
    if (parsed.is_object() && parsed.contains("session")) {
        csv << ", procedure " << parsed["session"]["procedure"]["name"].get<std::string>();
    }
    csv << "\n";
    analysis::write_raw_csv(csv, raw);
    Json body{{"session", session}};
    body["results"] = parsed;
    body["raw_csv"] = csv.str();
    // Issue 27 item 1: a session with a static record has its longest segment as static.csv
    // (t_s,gyro_counts at a constant interval), for `gyrocal export`. A 2 h record at 100 Hz
    // is 720,000 rows (~10 MB): sent in pages asked for by `static_from`, never whole, so no
    // reply outgrows a client's queue and a plain results request stays small.
    auto chunks = journal.static_chunks(session);
    if (!chunks) {
        return control::encode_error(id, ErrorCode::internal, chunks.error().describe());
    }
    if (!chunks.value().empty()) {
        auto segments = journal::join_static_chunks(chunks.value());
        if (!segments) {
            return control::encode_error(id, ErrorCode::internal, segments.error().describe());
        }
        if (const auto longest = journal::longest_segment(segments.value())) {
            const std::uint64_t rows = longest->counts.size();
            body["static_rows"] = rows;
            body["static_segments"] = segments.value().size();
            if (request.static_from) {
                const std::uint64_t from = *request.static_from;
                const std::uint64_t next = from + control::kStaticRowsPerReply;
                body["static_csv"] =
                    journal::static_csv(*longest, static_cast<std::size_t>(from),
                                        static_cast<std::size_t>(control::kStaticRowsPerReply));
                body["static_next"] = next < rows ? Json(next) : Json(nullptr);
            }
        }
    }
    return control::encode_ok(id, body);
}

// The current issued certificate when there is one (frozen at issue), else the draft made when
// the session finished: its PDF, or its DCC with format "xml".
std::string certificate_verb(const journal::Journal& journal, const Json& id,
                             const control::CertificateRequest& r) {
    const std::string& session = r.session;
    auto rec = journal.session(session);
    if (!rec) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    auto issued = journal.current_issued(session);
    if (!issued) {
        return control::encode_error(id, ErrorCode::internal, issued.error().describe());
    }
    Json body{{"session", session}};
    if (const auto& c = issued.value()) {
        body["issued"] = true;
        body["number"] = c->number;
        body["signatory"] = c->signatory;
        body["issued_at"] = c->issued_at;
        if (r.xml) {
            body["xml"] = c->xml;
        } else {
            body["pdf_base64"] = encode_base64(c->pdf);
        }
        return control::encode_ok(id, body);
    }
    body["issued"] = false;
    const auto none = [&] {
        return control::encode_error(id, ErrorCode::not_found,
                                     "session " + session + " has no certificate (it is " +
                                         std::string{journal::to_string(rec.value().state)} + ")");
    };
    if (r.xml) {
        auto xml = journal.certificate_xml(session);
        if (!xml) {
            return control::encode_error(id, ErrorCode::internal, xml.error().describe());
        }
        if (!xml.value() || xml.value()->empty()) {
            return none();
        }
        body["xml"] = *xml.value();
        return control::encode_ok(id, body);
    }
    auto pdf = journal.certificate(session);
    if (!pdf) {
        return control::encode_error(id, ErrorCode::internal, pdf.error().describe());
    }
    if (!pdf.value()) {
        return none();
    }
    body["pdf_base64"] = encode_base64(*pdf.value());
    return control::encode_ok(id, body);
}

std::string verify_verb(const journal::Journal& journal, const Json& id,
                        const std::string& session) {
    auto report = journal.verify(session);
    if (!report) {
        return control::encode_error(
            id,
            report.error().code == Errc::invalid_state ? ErrorCode::not_found : ErrorCode::internal,
            report.error().describe());
    }
    const auto& r = report.value();
    Json body{{"session", session},
              {"intact", r.ok()},
              {"rows", r.rows},
              {"discarded", r.discarded},
              {"message", r.describe()}};
    if (r.first_bad) {
        const auto& b = *r.first_bad;
        body["first_bad"] = {
            {"table", b.table},
            {"rowid", b.rowid},
            {"key", b.key},
            {"chain_seq", b.chain_seq ? Json(*b.chain_seq) : Json(nullptr)},
            {"problem", std::string{journal::to_string(b.problem)}},
            {"missing_seq", b.missing_seq != 0 ? Json(b.missing_seq) : Json(nullptr)},
            {"detail", b.detail}};
    }
    return control::encode_ok(id, body);
}

}  // namespace gyrocal::daemon
