// `gyrocal list`, `show` and `results`: what the daemon and its journal hold.

#include <iomanip>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/control/text.hpp"
#include "gyrocal/session/device_stats.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

std::string get(const Json& object, const char* name) {
    if (!object.is_object()) {
        return "-";
    }
    const auto it = object.find(name);
    return it == object.end() ? std::string{"-"} : text_of(*it);
}

}  // namespace

int list_command(bool json, const ClientOptions& options, std::ostream& out, std::ostream& err) {
    Json body;
    if (const int code = call(options, control::ListRequest{}, body, err); code != kExitOk) {
        return code;
    }
    if (json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    out << "stations:\n";
    const Json stations = body.value("stations", Json::array());
    if (stations.empty()) {
        out << "  (none)\n";
    }
    for (const auto& s : stations) {
        const bool online = s.value("online", false);
        out << "  " << std::left << std::setw(16) << get(s, "name") << std::setw(9)
            << (online ? "online" : "offline") << "session " << std::setw(18) << get(s, "session")
            << get(s, "file");
        if (const auto reason = get(s, "reason"); !online && reason != "-" && !reason.empty()) {
            out << "  (" << reason << ")";
        }
        out << "\n";
    }
    out << "sessions:\n";
    const Json sessions = body.value("sessions", Json::array());
    if (sessions.empty()) {
        out << "  (none)\n";
    }
    for (const auto& s : sessions) {
        out << "  " << std::left << std::setw(18) << get(s, "id") << std::setw(10)
            << get(s, "state") << std::setw(12) << get(s, "station") << get(s, "procedure") << "  "
            << get(s, "instrument_model") << " " << get(s, "instrument_serial") << "  "
            << get(s, "operator") << "  updated " << get(s, "updated_at") << "\n";
    }
    return kExitOk;
}

int show_command(const SessionArgs& a, const ClientOptions& options, std::ostream& out,
                 std::ostream& err) {
    int code = kExitOk;
    Json body;
    if (code = call(options, control::ShowRequest{a.session}, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    const Json s = body.value("session", Json::object());
    out << "session     " << get(s, "id") << ": " << get(s, "state");
    if (const auto reason = get(s, "reason"); reason != "-" && !reason.empty()) {
        out << " (" << reason << ")";
    }
    out << "\n"
        << "station     " << get(s, "station") << "  " << get(s, "station_file") << "  sha256 "
        << get(s, "station_sha256") << "\n"
        << "procedure   " << get(s, "procedure_file") << "  sha256 " << get(s, "procedure_sha256")
        << "\n"
        << "instrument  " << get(s, "instrument_model") << " " << get(s, "instrument_serial")
        << "\n"
        << "operator    " << get(s, "operator")
        << (s.value("unattended", false) ? " (unattended)" : "") << "\n"
        << "created     " << get(s, "created_at") << ", updated " << get(s, "updated_at") << "\n";
    if (const auto broken = get(s, "broken_reason"); broken != "-" && !broken.empty()) {
        out << "broken      " << broken << "\n";
    }
    if (const auto customer = get(s, "customer"); customer != "-" && !customer.empty()) {
        out << "customer    " << customer << "\n";
    }
    for (const auto& o : s.value("overrides", Json::array())) {
        out << "override    " << get(o, "what") << ": " << get(o, "reason") << " (" << get(o, "by")
            << ")\n";
    }
    for (const auto& c : body.value("certificates", Json::array())) {
        out << "certificate " << get(c, "number") << " issued " << get(c, "issued_at") << " by "
            << get(c, "signatory");
        if (const auto replaces = get(c, "replaces"); replaces != "-" && !replaces.empty()) {
            out << ", " << get(c, "correction") << " of " << replaces << ": " << get(c, "reason");
        }
        out << "\n";
    }
    const Json runs = body.value("runs", Json::object());
    out << "runs        " << get(runs, "committed") << "/" << get(runs, "total") << " committed, "
        << get(body, "readings") << " readings\n";
    // What each device did over the committed runs (the journal's device_stats), then the runs
    // in which one did more than answer.
    for (const auto& d : body.value("devices", Json::array())) {
        out << "device      " << get(d, "role") << " " << get(d, "device") << " over "
            << get(d, "runs") << " runs: " << control::printable(session::stats_line(d)) << "\n";
    }
    for (const auto& r : body.value("device_runs", Json::array())) {
        out << "  run " << get(r, "run_key") << ", " << get(r, "role") << ": "
            << control::printable(session::stats_line(r)) << "\n";
    }
    out << "events:\n";
    for (const auto& e : body.value("events", Json::array())) {
        out << "  " << std::right << std::setw(4) << get(e, "seq") << "  " << get(e, "wall_time")
            << "  t=" << format_hms(e.value("station_time_s", Json{})) << "  " << std::left
            << std::setw(8) << get(e, "kind") << " " << get(e, "reason") << "\n";
    }
    return kExitOk;
}

int results_command(const SessionArgs& a, const ClientOptions& options, std::ostream& out,
                    std::ostream& err) {
    int code = kExitOk;
    Json body;
    if (code = call(options, control::ResultsRequest{a.session}, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    const Json results = body.value("results", Json{});
    if (results.is_null()) {
        out << "session " << a.session << " has no results yet (the session has not finished); "
            << "`gyrocal export " << a.session << " --out DIR` saves its raw readings\n";
        return kExitOk;
    }
    out << results.dump(2) << "\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
