// `gyrocal preflight STATION PROCEDURE` (issue 24 item 5; docs/operating.md "Before a night"):
// the checks `start` makes, one line each (ok, FAIL or n/a and the reason), exit 0 only when
// none failed. Where gyrocald answers on its socket it is asked (the verb `preflight`), so the
// station's environment history it keeps is used for clause 6.2's soak: STATION is then the
// station's name (a file's stem is taken) and PROCEDURE a path in its procedures folder.
// Without a daemon (or with --local) the checks run here: STATION and PROCEDURE are files, the
// devices are brought up from this process, and the soak fails saying the history is the
// daemon's.

#include "preflight_command.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/preflight/preflight.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

int print_report(const Json& body, bool json, std::ostream& out) {
    if (json) {
        out << body.dump(2) << "\n";
    } else {
        for (const auto& c : body.value("checks", Json::array())) {
            char head[32];
            std::snprintf(head, sizeof head, "%-5s %-12s ",
                          c.value("outcome", std::string{"?"}).c_str(),
                          c.value("name", std::string{"?"}).c_str());
            out << head << c.value("reason", std::string{}) << "\n";
        }
    }
    return body.value("passed", false) ? kExitOk : kExitFailure;
}

Json report_json(const preflight::Report& report) {
    Json checks = Json::array();
    for (const auto& l : report.lines) {
        checks.push_back(Json{
            {"name", l.name}, {"outcome", preflight::to_string(l.outcome)}, {"reason", l.reason}});
    }
    return Json{{"passed", report.passed()}, {"checks", std::move(checks)}};
}

int local_preflight(const PreflightArgs& a, std::ostream& out, std::ostream& err) {
    drivers::PluginRegistry registry;
    for (const auto& e :
         registry.load_directory(a.plugins ? std::filesystem::path{*a.plugins}
                                           : drivers::PluginRegistry::default_directory())) {
        err << "warning: " << e.message << "\n";
    }
    station::Station st;
    try {
        st = station::load_station(a.station, &registry);
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            err << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    }
    const engine::CompileResult compiled = engine::compile_procedure(a.procedure, st.limits);
    if (!compiled.ok()) {
        for (const auto& e : compiled.errors) {
            err << "error: " << e.describe() << "\n";
        }
        return kExitBadInput;
    }
    preflight::PreflightInputs in{st,      registry, compiled.plan, a.out, "the output folder",
                                  nullptr, nullptr};
    const preflight::Report report = preflight::run_preflight(in, preflight::unix_now());
    Json body = report_json(report);
    body["local"] = true;
    return print_report(body, a.json, out);
}

}  // namespace

int preflight_command(const PreflightArgs& a, const ClientOptions& options, std::ostream& out,
                      std::ostream& err) {
    if (!a.local) {
        ConnectOptions connect_options;
        connect_options.socket_path = options.socket_path;
        connect_options.connect_timeout = options.timeout;
        // The checks bring the devices up: a reply may take a driver's connect timeouts.
        connect_options.read_timeout = std::max(options.timeout, std::chrono::milliseconds{60000});
        if (auto connection = ClientConnection::open(connect_options)) {
            control::PreflightRequest r;
            r.station = std::filesystem::path{a.station}.extension() == ".yaml"
                            ? std::filesystem::path{a.station}.stem().string()
                            : a.station;
            r.procedure = a.procedure;
            Json body;
            if (const int code = exchange(*connection.value(), r, body, err); code != kExitOk) {
                return code;
            }
            return print_report(body, a.json, out);
        }
        err << "gyrocal preflight: no daemon at " << options.socket_path
            << ": checked here, without the environment history gyrocald keeps\n";
    }
    return local_preflight(a, out, err);
}

}  // namespace gyrocal::cli
