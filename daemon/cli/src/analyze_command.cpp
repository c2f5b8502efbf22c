#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/results_json.hpp"

namespace gyrocal::cli {

namespace {

struct AnalyzeArgs {
    std::string data;
    std::optional<std::string> station;
    bool json = false;
    analysis::AnalysisOptions options;
};

// Returns an error text, or nothing when the arguments are good.
std::optional<std::string> parse_args(std::span<const std::string> args, AnalyzeArgs& out) {
    std::optional<double> k;
    bool welch = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        const auto value = [&]() -> std::optional<std::string> {
            if (i + 1 >= args.size()) {
                return std::nullopt;
            }
            return args[++i];
        };
        if (a == "--json") {
            out.json = true;
        } else if (a == "--welch") {
            welch = true;
        } else if (a == "--station") {
            const auto v = value();
            if (!v) {
                return "--station needs a file";
            }
            out.station = *v;
        } else if (a == "--k") {
            const auto v = value();
            if (!v) {
                return "--k needs a number";
            }
            double parsed = 0.0;
            const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), parsed);
            if (ec != std::errc{} || ptr != v->data() + v->size() || !std::isfinite(parsed) ||
                parsed <= 0.0 || parsed > 10.0) {
                return "--k: expected a coverage factor in (0, 10], got '" + *v + "'";
            }
            k = parsed;
        } else if (a == "--consistency") {
            const auto v = value();
            if (v == "from-reference") {
                out.options.consistency = metrology::ConsistencyVariant::from_reference;
            } else if (v == "range") {
                out.options.consistency = metrology::ConsistencyVariant::range;
            } else {
                return "--consistency: expected from-reference or range";
            }
        } else if (!a.empty() && a.front() == '-') {
            return "unknown option '" + a + "'";
        } else if (out.data.empty()) {
            out.data = a;
        } else {
            return "more than one data file given ('" + out.data + "', '" + a + "')";
        }
    }
    if (out.data.empty()) {
        return "no data file given";
    }
    if (k && welch) {
        return "--k and --welch exclude each other: a fixed k, or k = t95(ν_eff)";
    }
    if (welch) {
        out.options.coverage = metrology::Coverage::welch(0.95);
    } else if (k) {
        out.options.coverage = metrology::Coverage::fixed(*k);
    }
    return std::nullopt;
}

}  // namespace

int analyze_command(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    AnalyzeArgs a;
    if (const auto problem = parse_args(args, a)) {
        err << "gyrocal analyze: " << *problem << "\n"
            << "usage: gyrocal analyze FILE [--station FILE] [--json] [--k N] [--welch]"
               " [--consistency from-reference|range]\n";
        return kExitBadInput;
    }
    try {
        const analysis::StationInputs station = a.station
                                                    ? analysis::load_station_inputs(*a.station)
                                                    : analysis::default_station_inputs();
        const analysis::RawDataSet data = analysis::read_raw_csv(a.data);
        const analysis::AnalysisResult result = analysis::analyze(data, station, a.options);
        // Render completely before writing, so a failure never leaves half an answer.
        std::ostringstream rendered;
        if (a.json) {
            rendered << report::results_json(result).dump(2) << "\n";
        } else {
            report::write_appendix_b_table(rendered, result);
        }
        out << rendered.str();
        out.flush();
        return kExitOk;
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            err << "error: " << d.describe() << "\n";
        }
        return kExitBadInput;
    }
}

}  // namespace gyrocal::cli
