#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

#include "commands.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/outputs/outputs.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::cli {

namespace {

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
    in.identity.software = outputs::software_version();
    in.identity.raw_sha256 = data.sha256;
    if (st) {
        in.standards = outputs::standards_used(*st);
        in.identity.place = st->location;
    }
    in.result = &result;
    in.raw = &data;
    return in;
}

// The analysis the options ask for (--k, --welch, --mc-seed, --consistency).
analysis::AnalysisOptions analysis_options(const AnalyzeArgs& a) {
    analysis::AnalysisOptions options;
    if (a.welch) {
        options.coverage = metrology::Coverage::welch(0.95);
    } else if (a.k) {
        options.coverage = metrology::Coverage::fixed(*a.k);
    }
    if (a.mc_seed) {
        options.mc_seed = *a.mc_seed;
    }
    if (a.consistency == "from-reference") {
        options.consistency = metrology::ConsistencyVariant::from_reference;
    } else if (a.consistency == "range") {
        options.consistency = metrology::ConsistencyVariant::range;
    }
    return options;
}

}  // namespace

int analyze_command(const AnalyzeArgs& a, std::ostream& out, std::ostream& err) {
    try {
        // The station's Type B inputs; no device is made, so no driver need be installed.
        std::optional<station::Station> st;
        if (a.station) {
            st = station::load_station(*a.station);
        }
        const analysis::RawDataSet data = analysis::read_raw_csv(a.data);
        const analysis::AnalysisResult result = analysis::analyze(
            data, st ? st->inputs : analysis::default_station_inputs(), analysis_options(a));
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
