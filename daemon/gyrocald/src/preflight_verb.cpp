// The preflight verb and the environment history (issue 24 item 5; docs/operating.md "Before a
// night"). The verb is checked on the loop (the station, its one session, the procedure's
// path), the station read, the plan compiled and the checks made on the compile worker, which
// brings the devices up and lets them go; the reply comes back on the loop. The history: one
// sample of each station's environment sensor every environment_sample_s, taken from the
// live session's last reading while one runs (the session owns the sensor) and else by
// connecting the sensor on the compile worker, appended to environment/STATION.history
// beside the journal (not in its chain), which a restart reloads.

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>

#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/daemon/server.hpp"
#include "gyrocal/daemon/start_policy.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/preflight/preflight.hpp"
#include "gyrocal/runner/device_lifecycle.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

namespace {

constexpr double kHistoryKeepS = 24.0 * 3600.0;

// The reply's body: `passed` and the checks, in the order made.
Json preflight_json(const preflight::Report& report) {
    Json checks = Json::array();
    for (const auto& l : report.lines) {
        checks.push_back(Json{
            {"name", l.name}, {"outcome", preflight::to_string(l.outcome)}, {"reason", l.reason}});
    }
    return Json{{"passed", report.passed()}, {"checks", std::move(checks)}};
}

}  // namespace

std::filesystem::path Server::history_file(const std::string& station) const {
    return config_.database.parent_path() / "environment" / (station + ".history");
}

preflight::EnvironmentHistory& Server::history(const std::string& station) {
    auto it = histories_.find(station);
    if (it == histories_.end()) {
        auto h = std::make_unique<preflight::EnvironmentHistory>(
            history_file(station), kHistoryKeepS, config_.environment_sample_s);
        std::string why;
        if (!h->load(why)) {
            spdlog::warn("station {}: environment history: {}", station, why);
        }
        it = histories_.emplace(station, std::move(h)).first;
    }
    return *it->second;
}

// On the compile worker: the checks, with the history as the loop copied it.
preflight::Report Server::run_checks(const station::Station& parsed, const std::string& station,
                                     const engine::Plan& plan,
                                     const std::vector<preflight::EnvironmentSample>& history) {
    preflight::PreflightInputs in{
        parsed,   registry_,           plan, config_.database.parent_path(), "the journal's folder",
        &history, station_log(station)};
    return preflight::run_preflight(in, preflight::unix_now());
}

std::optional<std::string> Server::preflight(const Json& id, const control::PreflightRequest& r,
                                             ReplyFn done) {
    const StationInfo* st = station(r.station);
    if (st == nullptr) {
        return control::encode_error(id, ErrorCode::not_found, "no station '" + r.station + "'");
    }
    if (const session::Session* s = sessions_.running_on(st->name)) {
        return control::encode_error(id, ErrorCode::busy,
                                     "station " + st->name + " is running session " + s->id() +
                                         "; its devices are the session's");
    }
    auto resolved = resolve_procedure(config_.procedures, r.procedure);
    if (const auto* refused = std::get_if<StartRefusal>(&resolved)) {
        return control::encode_error(id, refused->code, refused->message);
    }
    const std::filesystem::path file = std::get<std::filesystem::path>(std::move(resolved));
    const std::string name = st->name;
    const std::filesystem::path station_file = st->file;
    auto samples = history(name).recent(preflight::unix_now());
    asio::post(compile_pool_, [this, done = std::move(done), id, r, name, station_file, file,
                               samples = std::move(samples)] {
        std::string reply;
        try {
            station::Station parsed = station::load_station(station_file, &registry_);
            engine::CompileResult compiled =
                engine::compile_procedure(file.string(), parsed.limits);
            if (!compiled.ok()) {
                reply = control::encode_error(id, ErrorCode::bad_request,
                                              "procedure " + r.procedure + " does not compile: " +
                                                  compiled.errors.front().describe());
            } else {
                const preflight::Report report = run_checks(parsed, name, compiled.plan, samples);
                Json body = preflight_json(report);
                body["station"] = name;
                body["procedure"] = r.procedure;
                reply = control::encode_ok(id, body);
            }
        } catch (const InputError& e) {
            reply = control::encode_error(id, ErrorCode::invalid_state,
                                          "station " + name + ": " + e.summary());
        } catch (const std::exception& e) {
            reply = control::encode_error(id, ErrorCode::internal,
                                          std::string{"preflight failed: "} + e.what());
        }
        asio::post(io_, [done, reply = std::move(reply)]() mutable { done(std::move(reply)); });
    });
    return std::nullopt;
}

void Server::sample_environment() {
    const auto now = std::chrono::steady_clock::now();
    if (sampling_ > 0 || now - last_environment_sample_ <
                             std::chrono::duration<double>(config_.environment_sample_s)) {
        return;
    }
    last_environment_sample_ = now;
    const double t = preflight::unix_now();
    for (const auto& st : stations_) {
        if (!st.parsed || !st.parsed->root["environment"].IsDefined()) {
            continue;  // no sensor: nothing to keep (the soak check says so)
        }
        if (const session::Session* s = sessions_.running_on(st.name)) {
            // The session owns the sensor: its last reading.
            const Json status = s->status();
            const Json e = status.value("environment", Json{});
            if (e.is_object() && e.contains("temperature_c") && e.contains("humidity_pct")) {
                std::string why;
                if (!history(st.name).append(
                        {t, e["temperature_c"].get<double>(), e["humidity_pct"].get<double>()},
                        why)) {
                    spdlog::warn("station {}: environment history: {}", st.name, why);
                }
            }
            continue;
        }
        // Between sessions: the sensor alone, connected and let go on the compile worker (so
        // never at once with a start's own checks, which run there too).
        ++sampling_;
        const std::string name = st.name;
        const std::filesystem::path file = st.file;
        asio::post(compile_pool_, [this, name, file, t] {
            std::optional<preflight::EnvironmentSample> sample;
            std::string why;
            try {
                station::Station parsed = station::load_station(file, &registry_);
                RealClock real;
                VirtualClock simulated;
                Clock& clock =
                    parsed.simulated ? static_cast<Clock&>(simulated) : static_cast<Clock&>(real);
                drivers::StationDevices devices =
                    station::make_devices(parsed, registry_, clock, station_log(name));
                if (devices.environment) {
                    runner::LifecyclePolicy probe;
                    probe.activate = false;
                    if (const auto failed = runner::bring_up({devices.environment.get()}, probe)) {
                        why = failed->error().describe();
                    } else if (auto r = devices.environment->read(); !r) {
                        why = r.error().describe();
                    } else {
                        sample = preflight::EnvironmentSample{t, r.value().temperature_c,
                                                              r.value().humidity_pct};
                    }
                    runner::let_go({devices.environment.get()});
                }
            } catch (const std::exception& e) {
                why = e.what();
            }
            asio::post(io_, [this, name, sample, why] {
                --sampling_;
                if (sample) {
                    std::string problem;
                    if (!history(name).append(*sample, problem)) {
                        spdlog::warn("station {}: environment history: {}", name, problem);
                    }
                } else if (!why.empty()) {
                    spdlog::debug("station {}: environment not sampled: {}", name, why);
                }
            });
        });
    }
}

}  // namespace gyrocal::daemon
