// `gyrocal run --station S --procedure P --out DIR`: a calibration in-process, without the
// daemon, for the demo and for scripts. Writes DIR/raw.csv (every reading, the `gyrocal
// analyze` format) and DIR/results.json (the analysis plus the session's identity), each
// atomically.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "atomic_file.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/runner/runner.hpp"

namespace gyrocal::cli {

namespace {

struct RunArgs {
    std::string station;
    std::string procedure;
    std::string out;
    bool json = false;
    bool yes = false;  // answer every operator prompt (scripted runs on a simulated station)
    std::optional<std::string> plugins;
    std::string instrument_model = "unknown";
    std::string instrument_serial = "unknown";
    std::string operator_name = "unknown";
    std::string session_id;
};

std::optional<std::string> parse(std::span<const std::string> args, RunArgs& a) {
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& k = args[i];
        const auto value = [&]() -> std::optional<std::string> {
            return i + 1 < args.size() ? std::optional<std::string>{args[++i]} : std::nullopt;
        };
        std::string* target = k == "--station"             ? &a.station
                              : k == "--procedure"         ? &a.procedure
                              : k == "--out"               ? &a.out
                              : k == "--instrument-model"  ? &a.instrument_model
                              : k == "--instrument-serial" ? &a.instrument_serial
                              : k == "--operator"          ? &a.operator_name
                              : k == "--session-id"        ? &a.session_id
                                                           : nullptr;
        if (target != nullptr) {
            const auto v = value();
            if (!v) {
                return k + " needs a value";
            }
            *target = *v;
        } else if (k == "--plugins") {
            a.plugins = value();
            if (!a.plugins) {
                return "--plugins needs a directory";
            }
        } else if (k == "--json") {
            a.json = true;
        } else if (k == "--yes") {
            a.yes = true;
        } else {
            return "unexpected argument '" + k + "'";
        }
    }
    if (a.station.empty() || a.procedure.empty() || a.out.empty()) {
        return "--station, --procedure and --out are required";
    }
    return std::nullopt;
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string hms(double s) {
    const auto total = static_cast<long long>(std::llround(std::max(0.0, s)));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%lldh%02lldm%02llds", total / 3600, (total / 60) % 60,
                  total % 60);
    return buf;
}

std::string utc_date() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[16];
    std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
    return buf;
}

// The station's name and the standard (the turntable) as the station file states them.
void describe_station(const std::string& station, report::CertificateInput& in) {
    const YAML::Node root = load_yaml_file(station);
    const auto text = [](const YAML::Node& n, const char* key) {
        if (!n.IsDefined() || !n.IsMap()) {
            return std::string{};
        }
        const YAML::Node v = n[key];
        return v.IsDefined() && v.IsScalar() ? v.Scalar() : std::string{};
    };
    in.identity.station_name = text(root["station"], "name");
    const YAML::Node table = root["turntable"];
    report::StandardUsed standard;
    standard.name = "low-speed turntable (reference standard, clause 6.1)";
    standard.model = text(table, "model");
    standard.serial = text(table, "serial");
    standard.certificate = text(table, "certificate");
    in.standards.push_back(standard);
}

bool station_is_simulated(const std::string& station) {
    const YAML::Node root = load_yaml_file(station);
    return root.IsMap() && root["sim"].IsDefined();
}

}  // namespace

int run_command(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    RunArgs a;
    if (const auto problem = parse(args, a)) {
        err << "gyrocal run: " << *problem << "\n"
            << "usage: gyrocal run --station FILE --procedure FILE --out DIR [--json]\n"
               "       [--instrument-model M] [--instrument-serial S] [--operator NAME]\n"
               "       [--session-id ID] [--plugins DIR] [--yes]\n";
        return kExitBadInput;
    }
    try {
        // Everything that can be wrong with the inputs is found before anything moves.
        const engine::StationLimits limits = engine::load_station_limits(a.station);
        const engine::CompileResult compiled = engine::compile_procedure(a.procedure, limits);
        if (!compiled.ok()) {
            for (const auto& d : compiled.errors) {
                err << "error: " << d.describe() << "\n";
            }
            return kExitBadInput;
        }
        const analysis::StationInputs inputs = analysis::load_station_inputs(a.station);
        drivers::PluginRegistry registry;
        for (const auto& e :
             registry.load_directory(a.plugins ? std::filesystem::path{*a.plugins}
                                               : drivers::PluginRegistry::default_directory())) {
            err << "warning: " << e.message << "\n";
        }
        // A simulated station runs in virtual time: hours of dwell in seconds.
        std::unique_ptr<Clock> clock;
        if (station_is_simulated(a.station)) {
            clock = std::make_unique<VirtualClock>();
        } else {
            clock = std::make_unique<RealClock>();
        }
        drivers::StationDevices devices =
            drivers::load_station_devices(a.station, registry, *clock);
        const std::filesystem::path dir = a.out;
        std::filesystem::create_directories(dir);

        if (a.session_id.empty()) {
            const auto now = std::chrono::system_clock::now().time_since_epoch();
            a.session_id =
                "run-" +
                std::to_string(std::chrono::duration_cast<std::chrono::seconds>(now).count());
        }
        const engine::Plan& plan = compiled.plan;
        runner::Runner run(plan, limits, devices, *clock);
        const bool tty = ::isatty(STDERR_FILENO) != 0;
        std::size_t last_run = engine::kNoRun;
        int last_percent = -1;
        run.on_progress([&](const runner::Progress& p) {
            const int percent = static_cast<int>(p.percent);
            if (p.run == last_run && percent == last_percent) {
                return;
            }
            last_run = p.run;
            last_percent = percent;
            char line[256];
            std::snprintf(line, sizeof line, "[%3d%%] run %zu/%zu, %zu readings, ETA %s: %s",
                          percent, p.run == engine::kNoRun ? 0 : p.run + 1, p.runs, p.readings,
                          hms(p.eta_s).c_str(), p.step.c_str());
            err << (tty ? "\r\033[K" : "") << line << (tty ? "" : "\n");
        });
        run.on_prompt([&](const std::string& text) {
            if (a.yes) {
                err << "\nprompt: " << text << " (--yes: confirmed)\n";
                return true;
            }
            if (::isatty(STDIN_FILENO) == 0) {
                err << "\nprompt: " << text << " (no operator: refusing)\n";
                return false;
            }
            err << "\n" << text << " [y/N] ";
            std::string answer;
            std::getline(std::cin, answer);
            return answer == "y" || answer == "Y" || answer == "yes";
        });
        const auto result = run.run();
        if (tty) {
            err << "\n";
        }

        analysis::RawDataSet data;
        data.source = (dir / "raw.csv").string();
        data.readings = run.readings();
        std::ostringstream csv;
        csv << "# gyrocal raw readings: session " << a.session_id << ", procedure "
            << plan.procedure << "\n";
        analysis::write_raw_csv(csv, data.readings);
        if (!write_atomically(dir / "raw.csv", csv.str(), err)) {
            return kExitFailure;
        }
        if (!result) {
            err << "error: " << result.error().describe() << "\n"
                << "the " << data.readings.size() << " readings taken are in " << data.source
                << "\n";
            return kExitFailure;
        }

        analysis::AnalysisOptions options;
        options.consistency = plan.consistency == "range"
                                  ? metrology::ConsistencyVariant::range
                                  : metrology::ConsistencyVariant::from_reference;
        analysis::AnalysisResult analysed = analysis::analyze(data, inputs, options);
        for (const auto& f : run.flags()) {
            analysed.flags.push_back(f);
        }
        nlohmann::ordered_json j = report::results_json(analysed);
        std::string procedure_text;
        for (const auto& f : plan.files) {
            procedure_text += read_file(f);
        }
        const auto& c = run.conditions();
        const auto opt = [](const std::optional<double>& v) {
            return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
        };
        j["session"] = {
            {"id", a.session_id},
            {"instrument", {{"model", a.instrument_model}, {"serial", a.instrument_serial}}},
            {"operator", a.operator_name},
            {"station", {{"file", a.station}, {"sha256", sha256_hex(read_file(a.station))}}},
            {"procedure",
             {{"name", plan.procedure},
              {"files", plan.files},
              {"sha256", sha256_hex(procedure_text)}}},
            {"clock", clock->is_virtual() ? "virtual" : "real"},
            {"station_time_s", seconds_between(Clock::time_point{}, clock->now())},
            {"readings", data.readings.size()},
            {"conditions",
             {{"temperature_min_c", opt(c.temperature_min_c)},
              {"temperature_max_c", opt(c.temperature_max_c)},
              {"humidity_min_pct", opt(c.humidity_min_pct)},
              {"humidity_max_pct", opt(c.humidity_max_pct)}}}};
        if (!write_atomically(dir / "results.json", j.dump(2) + "\n", err)) {
            return kExitFailure;
        }
        report::CertificateInput cert;
        cert.identity.session_id = a.session_id;
        cert.identity.instrument_model = a.instrument_model;
        cert.identity.instrument_serial = a.instrument_serial;
        cert.identity.operator_name = a.operator_name;
        cert.identity.date = utc_date();
        cert.identity.procedure = plan.procedure;
        cert.identity.procedure_hash = "sha256:" + sha256_hex(procedure_text);
        cert.conditions = {c.temperature_min_c, c.temperature_max_c, c.humidity_min_pct,
                           c.humidity_max_pct};
        describe_station(a.station, cert);
        cert.result = &analysed;
        cert.raw = &data;
        if (auto r = report::write_certificate_pdf(cert, dir / "certificate.pdf"); !r) {
            err << "error: " << r.error().describe() << "\n";
            return kExitFailure;
        }
        if (a.json) {
            out << j.dump(2) << "\n";
        } else {
            report::write_appendix_b_table(out, analysed);
            out << "\nwrote " << (dir / "raw.csv").string() << ", "
                << (dir / "results.json").string() << " and " << (dir / "certificate.pdf").string()
                << "\n";
        }
        return kExitOk;
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            err << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    }
}

}  // namespace gyrocal::cli
