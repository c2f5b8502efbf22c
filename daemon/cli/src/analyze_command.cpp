#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/session/outputs.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::cli {

namespace {

struct AnalyzeArgs {
    std::string data;
    std::optional<std::string> station;
    bool json = false;
    analysis::AnalysisOptions options;
    std::optional<std::string> certificate;  // --certificate FILE
    std::string instrument_model = "unknown";
    std::string instrument_serial = "unknown";
    std::string operator_name = "unknown";
    std::optional<std::string> session_id;
};

constexpr const char* kUsage =
    "usage: gyrocal analyze FILE [--station FILE] [--json] [--k N] [--welch]"
    " [--consistency from-reference|range]\n"
    "                       [--certificate FILE [--instrument-model M] [--instrument-serial S]"
    " [--operator NAME] [--session-id ID]]\n";

// Today's date (UTC), ISO 8601.
std::string today() {
    const auto days = std::chrono::floor<std::chrono::days>(std::chrono::system_clock::now());
    const std::chrono::year_month_day ymd{days};
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                  static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
    return buf;
}

// The station's name (station.name in its YAML), else the file's name.
std::string station_name(const std::optional<station::Station>& st) {
    if (!st) {
        return "none (Appendix A's own figures)";
    }
    return !st->name.empty() ? st->name : std::filesystem::path(st->file).filename().string();
}

report::CertificateInput certificate_input(const AnalyzeArgs& a,
                                           const std::optional<station::Station>& st,
                                           const analysis::RawDataSet& data,
                                           const analysis::AnalysisResult& result) {
    report::CertificateInput in;
    const std::string date = today();
    in.identity.session_id =
        a.session_id ? *a.session_id
                     : "analyze-" + std::filesystem::path(a.data).stem().string() + "-" + date;
    in.identity.instrument_model = a.instrument_model;
    in.identity.instrument_serial = a.instrument_serial;
    in.identity.station_name = station_name(st);
    in.identity.operator_name = a.operator_name;
    in.identity.date = date;
    in.identity.procedure = "gyrocal analyze (re-analysis of the raw readings " +
                            std::filesystem::path(a.data).filename().string() + ")";
    in.identity.procedure_hash = "none (no procedure file was run)";
    in.identity.calibration_first = date;
    in.identity.calibration_last = date;
    in.identity.software = session::software_version();
    in.identity.raw_sha256 = data.sha256;
    if (st) {
        in.standards = session::standards_used(*st);
        in.identity.place = st->location;
    }
    in.result = &result;
    in.raw = &data;
    return in;
}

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
        } else if (a == "--certificate" || a == "--instrument-model" ||
                   a == "--instrument-serial" || a == "--operator" || a == "--session-id") {
            const auto v = value();
            if (!v || v->empty()) {
                return a + " needs a value";
            }
            if (a == "--certificate") {
                out.certificate = *v;
            } else if (a == "--instrument-model") {
                out.instrument_model = *v;
            } else if (a == "--instrument-serial") {
                out.instrument_serial = *v;
            } else if (a == "--operator") {
                out.operator_name = *v;
            } else {
                out.session_id = *v;
            }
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
        err << "gyrocal analyze: " << *problem << "\n" << kUsage;
        return kExitBadInput;
    }
    try {
        // The station's Type B inputs; no device is made, so no driver need be installed.
        std::optional<station::Station> st;
        if (a.station) {
            st = station::load_station(*a.station);
        }
        const analysis::RawDataSet data = analysis::read_raw_csv(a.data);
        const analysis::AnalysisResult result = analysis::analyze(
            data, st ? st->inputs : analysis::default_station_inputs(), a.options);
        // Render completely before writing, so a failure never leaves half an answer.
        std::ostringstream rendered;
        if (a.json) {
            rendered << report::results_json(result).dump(2) << "\n";
        } else {
            report::write_appendix_b_table(rendered, result);
        }
        if (a.certificate) {
            const auto written = report::write_certificate_pdf(
                certificate_input(a, st, data, result), *a.certificate);
            if (!written) {
                err << "gyrocal analyze: " << written.error().describe() << "\n";
                return kExitFailure;
            }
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
