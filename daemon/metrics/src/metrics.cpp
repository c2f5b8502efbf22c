#include "gyrocal/metrics/metrics.hpp"

#include <array>
#include <cstddef>
#include <map>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "gyrocal/metrics/exposition.hpp"

namespace gyrocal::metrics {

namespace {

using journal::SessionState;

// Every state a session can be in (journal.hpp), each shown even at 0, so a query for one
// that no session is in finds 0 rather than nothing.
constexpr std::array kStates{SessionState::created,   SessionState::running,  SessionState::paused,
                             SessionState::suspended, SessionState::finished, SessionState::aborted,
                             SessionState::broken};

// DEVSTATS' counts (docs/control-api.md "Control API"), each a counter family, in the order shown
// there.
struct DeviceCounter {
    const char* field;
    const char* name;
    const char* help;
};
constexpr std::array<DeviceCounter, 10> kDeviceCounters{{
    {"requests", "gyrocal_device_requests_total", "Operations asked of the device."},
    {"errors", "gyrocal_device_errors_total", "Operations that failed after the retries."},
    {"timeouts", "gyrocal_device_timeouts_total", "Requests that got no answer in time."},
    {"retries", "gyrocal_device_retries_total", "Requests sent again."},
    {"reconnects", "gyrocal_device_reconnects_total", "Links closed and opened again."},
    {"frames_lost", "gyrocal_device_frames_lost_total",
     "Gyro frames missing from the sequence numbers."},
    {"frames_duplicate", "gyrocal_device_frames_duplicate_total", "Gyro frames received twice."},
    {"frames_late", "gyrocal_device_frames_late_total", "Gyro frames that came out of order."},
    {"garbage", "gyrocal_device_garbage_total", "Bytes or frames that framed as nothing."},
    {"bad_checksums", "gyrocal_device_bad_checksums_total", "Frames whose checksum was wrong."},
}};

// The member `key` of `obj`, or nullptr when `obj` is no object or lacks it.
const Json* member(const Json& obj, std::string_view key) {
    if (!obj.is_object()) {
        return nullptr;
    }
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
}

// A number (not a bool: JSON keeps them apart), else nullopt; null is "not known".
std::optional<double> number(const Json& obj, std::string_view key) {
    const Json* v = member(obj, key);
    if (v == nullptr || !v->is_number()) {
        return std::nullopt;
    }
    return v->get<double>();
}

std::optional<double> number(const Json& obj, std::string_view key, std::string_view inner) {
    const Json* v = member(obj, key);
    return v == nullptr ? std::nullopt : number(*v, inner);
}

std::optional<std::string> text(const Json& obj, std::string_view key) {
    const Json* v = member(obj, key);
    if (v == nullptr || !v->is_string()) {
        return std::nullopt;
    }
    return v->get<std::string>();
}

std::optional<bool> boolean(const Json& obj, std::string_view key) {
    const Json* v = member(obj, key);
    if (v == nullptr || !v->is_boolean()) {
        return std::nullopt;
    }
    return v->get<bool>();
}

// The elements of an array; nothing for any other value.
const Json& elements(const Json& v) {
    static const Json kNone = Json::array();
    return v.is_array() ? v : kNone;
}

// A live session's labels: {session, station}; nullopt for one without an id.
std::optional<Labels> session_labels(const Json& status) {
    auto id = text(status, "id");
    if (!id) {
        return std::nullopt;
    }
    return Labels{{"session", std::move(*id)}, {"station", text(status, "station").value_or("")}};
}

// One family with a sample per live session, of what `value` finds in its STATUS.
template <class F>
void per_session(ExpositionWriter& w, const MetricsInput& in, std::string_view name,
                 std::string_view help, F&& value) {
    w.family(name, MetricType::gauge, help);
    for (const auto& s : elements(in.live_sessions)) {
        const auto labels = session_labels(s);
        const std::optional<double> v = value(s);
        if (labels && v) {
            w.sample(*labels, *v);
        }
    }
}

// One family with a sample per device of every live session: {session, station, role, device}.
template <class F>
void per_device(ExpositionWriter& w, const MetricsInput& in, std::string_view name, MetricType type,
                std::string_view help, F&& value) {
    w.family(name, type, help);
    for (const auto& s : elements(in.live_sessions)) {
        const auto base = session_labels(s);
        const Json* devices = member(s, "devices");
        if (!base || devices == nullptr) {
            continue;
        }
        for (const auto& d : elements(*devices)) {
            auto role = text(d, "role");
            const std::optional<double> v = value(d);
            if (!role || !v) {
                continue;
            }
            Labels labels = *base;
            labels.emplace_back("role", std::move(*role));
            labels.emplace_back("device", text(d, "device").value_or(""));
            w.sample(labels, *v);
        }
    }
}

std::optional<double> flag(bool b) {
    return b ? 1.0 : 0.0;
}

void build_families(ExpositionWriter& w, const MetricsInput& in) {
    w.family("gyrocal_build_info", MetricType::gauge,
             "Always 1; the daemon's release in its label.");
    w.sample({{"version", in.version}}, 1);

    w.family("gyrocal_start_time_seconds", MetricType::gauge,
             "When the daemon started, Unix time in seconds.");
    if (in.start_time_s) {
        w.sample({}, *in.start_time_s);
    }

    // Every session in the journal by state, from `list`.
    std::map<std::string, double> by_state;
    for (const auto state : kStates) {
        by_state[std::string{journal::to_string(state)}] = 0;
    }
    for (const auto& s : elements(in.sessions)) {
        if (const auto state = text(s, "state")) {
            by_state[*state] += 1;  // a state this program does not know is shown too
        }
    }
    w.family("gyrocal_sessions", MetricType::gauge,
             "Sessions in the journal, by state (every state shown, 0 included).");
    for (const auto state : kStates) {
        const std::string name{journal::to_string(state)};
        w.sample({{"state", name}}, by_state[name]);
        by_state.erase(name);
    }
    for (const auto& [state, n] : by_state) {
        w.sample({{"state", state}}, n);
    }

    w.family("gyrocal_station_online", MetricType::gauge,
             "1 when the station's devices answered when the daemon last connected them, else 0.");
    for (const auto& st : elements(in.stations)) {
        const auto name = text(st, "name");
        const auto online = boolean(st, "online");
        if (name && online) {
            w.sample({{"station", *name}}, *online ? 1 : 0);
        }
    }

    // Live sessions (`status`), labelled {session, station}.
    w.family("gyrocal_session_state", MetricType::gauge,
             "1 for the live session's current state, 0 for every other state.");
    for (const auto& s : elements(in.live_sessions)) {
        const auto labels = session_labels(s);
        const auto current = text(s, "state");
        if (!labels || !current) {
            continue;
        }
        for (const auto state : kStates) {
            Labels l = *labels;
            l.emplace_back("state", std::string{journal::to_string(state)});
            w.sample(l, journal::to_string(state) == *current ? 1 : 0);
        }
        // A live state the journal does not keep (issue 24.3): at a prompt, for the operator.
        Labels l = *labels;
        l.emplace_back("state", "waiting");
        w.sample(l, *current == "waiting" ? 1 : 0);
    }
    w.family("gyrocal_session_info", MetricType::gauge,
             "Always 1; a live session's procedure, operator and instrument in its labels.");
    for (const auto& s : elements(in.live_sessions)) {
        auto labels = session_labels(s);
        if (!labels) {
            continue;
        }
        const Json* instrument = member(s, "instrument");
        const Json& inst = instrument != nullptr ? *instrument : Json::object();
        labels->emplace_back("procedure", text(s, "procedure").value_or(""));
        labels->emplace_back("operator", text(s, "operator").value_or(""));
        labels->emplace_back("instrument_model", text(inst, "model").value_or(""));
        labels->emplace_back("instrument_serial", text(inst, "serial").value_or(""));
        w.sample(*labels, 1);
    }
    per_session(w, in, "gyrocal_session_progress_ratio",
                "Fraction of the session's readings done, 0 to 1 (STATUS progress_pct / 100).",
                [](const Json& s) -> std::optional<double> {
                    const auto pct = number(s, "progress_pct");
                    return pct ? std::optional<double>{*pct / 100.0} : std::nullopt;
                });
    per_session(w, in, "gyrocal_session_readings_committed",
                "Readings committed to the journal (a run redone on resume drops its own).",
                [](const Json& s) { return number(s, "readings", "committed"); });
    per_session(w, in, "gyrocal_session_readings_planned", "Readings the session's plan takes.",
                [](const Json& s) { return number(s, "readings", "total"); });
    per_session(w, in, "gyrocal_session_runs_planned", "Runs in the session's plan.",
                [](const Json& s) { return number(s, "run", "count"); });
    per_session(w, in, "gyrocal_session_eta_seconds",
                "Estimated station time left until the session's last reading, in seconds.",
                [](const Json& s) { return number(s, "eta_s"); });
    per_session(w, in, "gyrocal_session_elapsed_seconds",
                "Station time the session has run, in seconds.",
                [](const Json& s) { return number(s, "elapsed_s"); });
    per_session(w, in, "gyrocal_session_suspended",
                "1 while a suspender holds the session (state suspended), else 0.",
                [](const Json& s) -> std::optional<double> {
                    const auto state = text(s, "state");
                    return state ? flag(*state == "suspended") : std::nullopt;
                });
    w.family("gyrocal_session_suspender_active", MetricType::gauge,
             "1 for each condition that holds the live session suspended (clause 6.2).");
    for (const auto& s : elements(in.live_sessions)) {
        const auto labels = session_labels(s);
        const Json* suspenders = member(s, "suspenders");
        if (!labels || suspenders == nullptr) {
            continue;
        }
        for (const auto& t : elements(*suspenders)) {
            if (auto condition = text(t, "condition")) {
                Labels l = *labels;
                l.emplace_back("condition", std::move(*condition));
                w.sample(l, 1);
            }
        }
    }
    per_session(w, in, "gyrocal_session_prompt_pending",
                "1 while the session waits for an operator's confirm, else 0.",
                [](const Json& s) -> std::optional<double> {
                    const Json* p = member(s, "prompt");
                    return p != nullptr ? flag(p->is_object()) : std::nullopt;
                });

    // The live sessions' devices, labelled {session, station, role, device}.
    per_device(w, in, "gyrocal_device_link_up", MetricType::gauge,
               "1 while the device's link is open (state connected or active), else 0.",
               [](const Json& d) -> std::optional<double> {
                   const auto state = text(d, "state");
                   return state ? flag(*state == "connected" || *state == "active") : std::nullopt;
               });
    for (const auto& c : kDeviceCounters) {
        std::string help = c.help;
        help += " Counts from when the daemon made the device; a device made again starts at 0.";
        per_device(w, in, c.name, MetricType::counter, help,
                   [&c](const Json& d) { return number(d, c.field); });
    }
    per_device(w, in, "gyrocal_device_last_latency_seconds", MetricType::gauge,
               "The device's last answer's latency, in seconds.",
               [](const Json& d) -> std::optional<double> {
                   const auto ms = number(d, "last_latency_ms");
                   return ms ? std::optional<double>{*ms / 1000.0} : std::nullopt;
               });
    per_device(w, in, "gyrocal_device_max_latency_seconds", MetricType::gauge,
               "The device's longest answer latency so far, in seconds.",
               [](const Json& d) -> std::optional<double> {
                   const auto ms = number(d, "max_latency_ms");
                   return ms ? std::optional<double>{*ms / 1000.0} : std::nullopt;
               });

    // The laboratory as each live session last read it (STATUS environment), by station: one
    // session runs per station, so the station names the laboratory's sensor.
    const auto laboratory = [&](std::string_view name, std::string_view help,
                                std::string_view field) {
        w.family(name, MetricType::gauge, help);
        for (const auto& s : elements(in.live_sessions)) {
            const auto station = text(s, "station");
            const Json* env = member(s, "environment");
            const auto v = env != nullptr ? number(*env, field) : std::nullopt;
            if (station && v) {
                w.sample({{"station", *station}}, *v);
            }
        }
    };
    laboratory("gyrocal_laboratory_temperature_celsius",
               "The laboratory's temperature at the station's last reading, in degrees Celsius.",
               "temperature_c");
    laboratory("gyrocal_laboratory_relative_humidity_percent",
               "The laboratory's relative humidity at the station's last reading, in percent "
               "(0 to 100).",
               "humidity_pct");
    laboratory("gyrocal_laboratory_reading_time_seconds",
               "Station time of the laboratory's last reading, in seconds of the session's clock.",
               "t_s");

    const auto& h = in.commit_latency;
    w.family("gyrocal_journal_commit_duration_seconds", MetricType::histogram,
             "Time of each write transaction the journal committed (BEGIN IMMEDIATE to COMMIT "
             "synced), in seconds, since the daemon started.");
    w.histogram({}, h.upper_bounds_s, h.counts, h.sum_s);
}

}  // namespace

std::string render_metrics(const MetricsInput& input) {
    ExpositionWriter w;
    build_families(w, input);
    return w.text();
}

}  // namespace gyrocal::metrics
