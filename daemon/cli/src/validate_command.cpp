// `gyrocal validate --station S --procedure P [--json] [--plugins DIR]`: checks the station
// whole with the checker behind gyrocald's `start` and `--check` (its devices made through the
// plugins, none connected), compiles the procedure against its limits, and prints the plan,
// its station time and every error. A dry run: it opens no device and moves nothing.

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "commands.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::cli {

namespace {

nlohmann::json diagnostic_json(const Diagnostic& d) {
    return {{"file", d.where.file},
            {"line", d.where.line},
            {"column", d.where.column},
            {"field", d.field},
            {"message", d.message}};
}

nlohmann::json plan_json(const engine::Plan& plan, const engine::StationLimits& limits) {
    const auto durations = engine::op_durations_s(plan, limits);
    nlohmann::json runs = nlohmann::json::array();
    for (const auto& r : plan.runs) {
        double t = 0.0;
        for (std::size_t i = r.first_op; i < r.end_op; ++i) {
            t += durations[i];
        }
        runs.push_back({{"index", r.index},
                        {"key", r.key},
                        {"spec_clause", r.spec_clause},
                        {"pointing", std::string{to_string(r.pointing)}},
                        {"readings", r.readings},
                        {"first_op", r.first_op},
                        {"end_op", r.end_op},
                        {"estimated_duration_s", t},
                        {"where", r.where.describe()}});
    }
    nlohmann::json reused = nlohmann::json::array();
    for (const auto& r : plan.reused) {
        reused.push_back({{"key", r.key}, {"where", r.where.describe()}});
    }
    nlohmann::json items = nlohmann::json::array();
    for (const auto item : plan.analysis) {
        items.push_back(std::string{to_string(item)});
    }
    return {{"procedure", plan.procedure},
            {"spec_clause", plan.spec_clause},
            {"title", plan.title},
            {"files", plan.files},
            {"operations", plan.ops.size()},
            {"runs", runs},
            {"reused", reused},
            {"readings", plan.readings},
            {"analysis", items},
            {"consistency", plan.consistency}};
}

}  // namespace

int validate_command(const ValidateArgs& a, std::ostream& out, std::ostream& err) {
    const std::optional<std::string>& plugins = a.plugins;
    const std::string& station = a.station;
    drivers::PluginRegistry registry;
    for (const auto& e :
         registry.load_directory(plugins ? std::filesystem::path{*plugins}
                                         : drivers::PluginRegistry::default_directory())) {
        err << "warning: " << e.message << "\n";
    }
    engine::StationLimits limits;
    try {
        limits = station::load_station(station, &registry).limits;
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            err << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    }
    const engine::CompileResult result = engine::compile_procedure(a.procedure, limits);
    const double duration = engine::estimate_duration(result.plan, limits);
    std::ostringstream rendered;
    if (a.json) {
        nlohmann::json j = plan_json(result.plan, limits);
        j["valid"] = result.ok();
        j["estimated_duration_s"] = duration;
        j["station"] = {{"file", station},
                        {"max_rate_deg_s", limits.max_rate_deg_s},
                        {"accel_deg_s2", limits.accel_deg_s2},
                        {"pointing_time_s", limits.pointing_time_s},
                        {"motorised_pointing", limits.motorised_pointing}};
        j["errors"] = nlohmann::json::array();
        for (const auto& d : result.errors) {
            j["errors"].push_back(diagnostic_json(d));
        }
        j["warnings"] = nlohmann::json::array();
        for (const auto& d : result.warnings) {
            j["warnings"].push_back(diagnostic_json(d));
        }
        rendered << j.dump(2) << "\n";
    } else {
        engine::write_plan_summary(rendered, result.plan, limits);
        for (const auto& d : result.warnings) {
            rendered << "warning: " << d.describe() << "\n";
        }
        rendered << (result.ok()
                         ? "valid\n"
                         : "invalid: " + std::to_string(result.errors.size()) + " error(s)\n");
    }
    for (const auto& d : result.errors) {
        err << "error: " << d.describe() << "\n";
    }
    out << rendered.str();
    out.flush();
    return result.ok() ? kExitOk : kExitBadInput;
}

}  // namespace gyrocal::cli
