// The start verb (docs/control-api.md "Control API"): checked on the loop (the station, its one
// session, the procedure's path), the station read and the procedure compiled on the compile
// worker, then back on the loop the start policy (start_policy.hpp), the journal's record and
// events, and the session's thread.

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <random>

#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/server.hpp"
#include "gyrocal/daemon/start_policy.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/preflight/preflight.hpp"
#include "gyrocal/report/glyph_coverage.hpp"
#include "gyrocal/session/outputs.hpp"
#include "recorded_procedure.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

namespace {

std::string new_session_id(const std::string& station) {
    const std::string now = journal::utc_now();  // 2024-05-01T12:34:56.789Z
    std::string stamp;
    for (const char ch : now.substr(0, 19)) {
        if (ch != '-' && ch != ':') {
            stamp += ch;
        }
    }
    std::random_device rd;
    char tail[8];
    std::snprintf(tail, sizeof tail, "%04x", rd() & 0xFFFFU);
    return station + "-" + stamp + "-" + tail;
}

// The busy reply when a session still runs on `station` (one session per station).
std::optional<std::string> station_busy(const Json& id, const SessionRegistry& sessions,
                                        const std::string& station) {
    const session::Session* s = sessions.running_on(station);
    if (s == nullptr) {
        return std::nullopt;
    }
    return control::encode_error(id, ErrorCode::busy,
                                 "station " + station + " is running session " + s->id() + " (" +
                                     std::string{journal::to_string(s->state())} +
                                     "); one session per station");
}

}  // namespace

// What the compile worker makes of a start request: the station read and checked whole, and the
// plan compiled against it, or the error reply. Made off the event loop, because a station file
// and a procedure with its includes can take a second to read and compile (within the engine's
// limits), and every client and the watchdog would wait meanwhile.
struct Server::PreparedStart {
    std::optional<std::string> error;  // the reply, when the request is refused
    station::Station parsed;
    engine::CompileResult compiled;
    std::string procedure_text;
    // Issue 24 item 5: the station's environment history as the loop copied it, and the
    // preflight's checks when preflight_before_start.
    std::vector<preflight::EnvironmentSample> history;
    std::optional<preflight::Report> preflight;
};

std::optional<std::string> Server::start(const Json& id, const control::StartRequest& r,
                                         ReplyFn done) {
    const StationInfo* st = station(r.station);
    if (st == nullptr) {
        std::string names;
        for (const auto& s : stations_) {
            names += (names.empty() ? "" : ", ") + s.name;
        }
        return control::encode_error(
            id, ErrorCode::not_found,
            "no station '" + r.station + "' (stations: " + (names.empty() ? "none" : names) + ")");
    }
    if (const auto busy = station_busy(id, sessions_, st->name)) {
        return busy;
    }
    // The procedure: a path under the procedures folder, ".yaml" optional.
    auto resolved = resolve_procedure(config_.procedures, r.procedure);
    if (const auto* refused = std::get_if<StartRefusal>(&resolved)) {
        return control::encode_error(id, refused->code, refused->message);
    }
    const std::filesystem::path file = std::get<std::filesystem::path>(std::move(resolved));
    // The checks that need the files: on the compile worker; the reply comes back to `done`.
    const std::string station_name = st->name;
    const std::filesystem::path station_file = st->file;
    std::vector<preflight::EnvironmentSample> samples;
    if (config_.preflight_before_start) {
        samples = history(station_name).recent(preflight::unix_now());
    }
    asio::post(compile_pool_, [this, done = std::move(done), id, r, station_name, station_file,
                               file, samples = std::move(samples)] {
        auto job = std::make_shared<PreparedStart>();
        job->history = samples;
        try {
            prepare_start(*job, id, r, station_name, station_file, file);
        } catch (const std::exception& e) {
            job->error = control::encode_error(id, ErrorCode::internal,
                                               std::string{"start failed: "} + e.what());
        } catch (...) {
            job->error = control::encode_error(id, ErrorCode::internal, "start failed");
        }
        asio::post(io_, [this, done, id, r, file, job] {
            std::string reply;
            try {
                reply = job->error ? *job->error : commit_start(id, r, file, *job);
            } catch (const std::exception& e) {
                reply = control::encode_error(id, ErrorCode::internal,
                                              std::string{"start failed: "} + e.what());
            }
            done(std::move(reply));
        });
    });
    return std::nullopt;
}

// On the compile worker: touches no member but the registry (whose factories are called from
// session threads too) and nothing of the loop's.
void Server::prepare_start(PreparedStart& job, const Json& id, const control::StartRequest& r,
                           const std::string& station_name,
                           const std::filesystem::path& station_file,
                           const std::filesystem::path& file) {
    // The station as the file is now (an edit since the probe is seen), checked whole with its
    // devices made: every problem at file:line:column, before any session or journal row.
    try {
        job.parsed = station::load_station(station_file, &registry_);
    } catch (const InputError& e) {
        job.error = control::encode_error(id, ErrorCode::invalid_state,
                                          "station " + station_name + ": " + e.summary());
        return;
    }
    job.compiled = engine::compile_procedure(file.string(), job.parsed.limits);
    if (!job.compiled.ok()) {
        std::string text;
        for (std::size_t i = 0; i < job.compiled.errors.size() && i < 5; ++i) {
            text += (i ? "; " : "") + job.compiled.errors[i].describe();
        }
        job.error = control::encode_error(
            id, ErrorCode::bad_request, "procedure " + r.procedure + " does not compile: " + text);
        return;
    }
    // Exactly the texts compiled, not the files read again (issue 30 item 10).
    job.procedure_text = compiled_text(job.compiled);
    // Issue 24 item 5: the night's checks, here on the worker (they bring the devices up).
    if (config_.preflight_before_start) {
        job.preflight = run_checks(job.parsed, station_name, job.compiled.plan, job.history);
    }
}

// Back on the loop: the station may have been taken meanwhile; then the policy, the journal and
// the session.
namespace {

// Names the certificate's fonts cannot draw (issue 30.5): said in the start's reply and the log,
// so the operator can correct a name before the customer finds a box on the certificate.
Json name_warnings(const control::StartRequest& r) {
    Json out = Json::array();
    const std::pair<const char*, const std::string*> names[] = {
        {"operator", &r.operator_name},
        {"instrument_model", &r.instrument_model},
        {"instrument_serial", &r.instrument_serial},
        {"manufacturer", &r.manufacturer},
        {"customer", &r.customer},
        {"customer_address", &r.customer_address}};
    for (const auto& [field, text] : names) {
        const auto codes = report::undrawable_characters(*text);
        if (!codes.empty()) {
            out.push_back(std::string{"field '"} + field + "': " + report::code_point_list(codes) +
                          " in none of the certificate's fonts; the PDF will print a box there "
                          "(the DCC keeps the name exactly)");
        }
    }
    return out;
}

}  // namespace

std::string Server::commit_start(const Json& id, const control::StartRequest& r,
                                 const std::filesystem::path& file, PreparedStart& job) {
    const StationInfo* st = station(r.station);
    if (st == nullptr) {
        return control::encode_error(id, ErrorCode::not_found, "no station '" + r.station + "'");
    }
    if (const auto busy = station_busy(id, sessions_, st->name)) {
        return *busy;
    }
    engine::CompileResult& compiled = job.compiled;
    auto planned = plan_start(
        r, StartCandidate{st->name, st->file, job.parsed, compiled.plan, file, job.procedure_text},
        config_.laboratory, session::utc_date());
    if (const auto* refused = std::get_if<StartRefusal>(&planned)) {
        return control::encode_error(id, refused->code, refused->message);
    }
    StartPlan& plan = std::get<StartPlan>(planned);
    // Issue 24 item 5: a failed preflight refuses the start with its list, unless the request
    // gives the reason to run anyway: then one override event names every check it overrode.
    if (job.preflight && !job.preflight->passed()) {
        if (!r.override_reason) {
            return control::encode_error(
                id, ErrorCode::invalid_state,
                "station " + st->name + ": preflight failed: " + job.preflight->failures() +
                    " (the field override gives the reason to run anyway)");
        }
        plan.events.emplace_back(journal::EventKind::override,
                                 "preflight: " + job.preflight->failures() + ": overridden by " +
                                     r.operator_name + ": " + *r.override_reason);
    }
    journal::SessionRecord rec = std::move(plan.record);
    rec.id = new_session_id(st->name);
    rec.procedure_files = recorded_files(compiled, file);
    if (auto created = journal_.create_session(rec); !created) {
        return control::encode_error(id, ErrorCode::internal, created.error().describe());
    }
    auto stored = journal_.session(rec.id);
    if (stored) {
        rec = stored.value();
    }
    // docs/control-api.md "Control API": events carry the journal's kinds, so the start (and each
    // override) goes to the subscribers as well as to the journal, before any of the
    // session's own events (the same loop queue, posted before the session's thread starts).
    std::vector<std::pair<std::string, Json>> journalled;  // kind, fields
    for (const auto& [kind, reason] : plan.events) {
        Json fields{{"reason", reason}, {"station_time_s", 0.0}};
        if (auto e = journal_.append_event(rec.id, kind, reason, 0.0)) {
            fields["seq"] = e.value().seq;
        }
        journalled.emplace_back(std::string{journal::to_string(kind)}, std::move(fields));
    }
    // The plan just compiled and snapshotted is the one the session runs.
    Json reply{{"session", rec.id},
               {"state", "running"},
               {"runs", compiled.plan.runs.size()},
               {"readings", compiled.plan.readings},
               {"estimate_s", engine::estimate_duration(compiled.plan, job.parsed.limits)}};
    if (Json warnings = name_warnings(r); !warnings.empty()) {
        for (const auto& w : warnings) {
            spdlog::warn("session {}: {}", rec.id, w.get<std::string>());
        }
        reply["warnings"] = std::move(warnings);
    }
    std::string why;
    auto s = make_session(rec, *st, false, std::move(compiled.plan), why);
    if (!s) {
        (void)journal_.mark_broken(rec.id, why);
        return control::encode_error(id, ErrorCode::internal, why);
    }
    spdlog::info("session {}: started by {}: {} on {}", rec.id, rec.operator_name, r.procedure,
                 st->name);
    for (const auto& [kind, fields] : journalled) {
        post_event(rec.id, kind, fields);  // not logged again: the line above says it
    }
    s->start();
    sessions_.add(std::move(s));
    return control::encode_ok(id, reply);
}

}  // namespace gyrocal::daemon
