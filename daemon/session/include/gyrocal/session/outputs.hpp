#pragma once
// A finished session's outputs, made one way for `gyrocal run` and for the daemon: raw.csv
// (every reading), results.json (the analysis and the session's identity) and the
// certificate (Appendix B, PDF). Both callers hand in the readings, flags and conditions they
// hold (the runner's, or the journal's), so the same readings give byte-identical files.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/engine/plan.hpp"
#include "gyrocal/runner/runner.hpp"

namespace gyrocal::session {

struct SessionIdentity {
    std::string id;
    std::string instrument_model = "unknown";
    std::string instrument_serial = "unknown";
    std::string operator_name = "unknown";
    std::string date;  // YYYY-MM-DD (UTC): the certificate's date and the PDF's creation date
};

struct OutputsInput {
    const engine::Plan* plan = nullptr;
    std::string station_file;  // for the identity block and the station's inputs
    SessionIdentity identity;
    std::vector<analysis::RawReading> readings;  // in plan order
    std::vector<analysis::Flag> flags;           // raised while measuring; repeats are dropped
    runner::Conditions conditions;
    bool virtual_clock = false;
    double station_time_s = 0.0;
};

struct Outputs {
    std::string raw_csv;
    std::string results_json;  // pretty-printed, with a trailing newline
    std::vector<std::uint8_t> certificate_pdf;
    analysis::AnalysisResult analysed;
};

// The concatenated text of the plan's files (what the procedure's SHA-256 is taken over).
std::string procedure_text(const engine::Plan& plan);
std::string read_text_file(const std::string& path);

// Analyses the readings and draws the certificate. Errors: the station's inputs (InputError is
// thrown, as load_station_inputs does) or the PDF (Errc::io).
Result<Outputs> make_outputs(const OutputsInput& in);

// Today's date, UTC, YYYY-MM-DD.
std::string utc_date();

}  // namespace gyrocal::session
