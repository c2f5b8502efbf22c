#pragma once
// The offline commands of the command line (analyze, run, drivers, validate) and what every
// command shares: each takes the values CLI11 parsed for it (app.cpp declares the options) and
// does its work. Private to the cli library.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace gyrocal::cli {

// Prints "gyrocal COMMAND: problem" and the hint to its help; returns kExitBadInput. For what
// the parser cannot check itself (a date's form, a text's length).
int usage_error(std::ostream& err, const std::string& command, const std::string& problem);

// `gyrocal analyze FILE [...]`
struct AnalyzeArgs {
    std::string data;
    std::optional<std::string> station;
    bool json = false;
    std::optional<double> k;                 // a fixed coverage factor in (0, 10]
    bool welch = false;                      // k = t95(ν_eff)
    std::optional<std::uint64_t> mc_seed;    // --mc-seed N: the Monte Carlo's seed
    std::string consistency;                 // from-reference | range; empty: the default
    std::optional<std::string> certificate;  // --certificate FILE
    std::string instrument_model = "unknown";
    std::string instrument_serial = "unknown";
    std::string operator_name = "unknown";
    std::optional<std::string> session_id;
};
int analyze_command(const AnalyzeArgs& a, std::ostream& out, std::ostream& err);

// `gyrocal allan FILE.csv [--counts-per-deg K | --station S] [--json]` (issue 27.3): the
// Allan deviation of a static record (static.csv); exit 2 on bad input, at FILE:LINE:COL.
struct AllanArgs {
    std::string data;
    std::optional<double> counts_per_deg;  // K, counts/°
    std::optional<std::string> station;    // or the station's gyro.counts_per_deg
    bool json = false;
};
int allan_command(const AllanArgs& a, std::ostream& out, std::ostream& err);

// `gyrocal run --station S --procedure P --out DIR [...]`: a calibration in-process. Exit 2
// only before anything moved; once the run has begun every failure (a device, a prompt, the
// analysis of a listed item) is exit 1, with DIR/raw.csv holding the readings taken.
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
    std::string date;        // the certificate's, YYYY-MM-DD; today (UTC) by default
    std::string laboratory;  // the laboratory file; empty: none
    std::string customer;
    std::string customer_address;
    std::string manufacturer;
    std::optional<std::string> override_reason;  // runs with a standard past its due date
    // A recalibration interval agreed with this customer (ISO/IEC 17025 7.8.4.3).
    std::optional<int> recalibration_months;
    std::string language = "zh-en";
    // The station key (its .pub, or the key) whose fingerprint the certificate states, as the
    // daemon's do (issue 30 item 2); `gyrocal run` keeps no journal to sign.
    std::optional<std::string> station_key;
    std::string station_key_fingerprint;  // filled in from station_key
};
int run_command(RunArgs a, std::ostream& out, std::ostream& err);

// `gyrocal drivers [--plugins DIR]`: exit 1 when a plugin in DIR failed to load.
struct DriversArgs {
    std::optional<std::string> plugins;
};
int drivers_command(const DriversArgs& a, std::ostream& out, std::ostream& err);

// `gyrocal probe STATION DEVICE [--raw]` (issue 28.5): exit 0 when every operation answered
// and parsed, 1 at the first that did not, 2 on a bad station or protocol file.
struct ProbeArgs {
    std::string station;
    std::string device = "turntable";
    bool raw = false;
    double step_deg = 1.0;    // the small move, there and back
    double rate_deg_s = 2.0;  // at this rate
};
int probe_command(const ProbeArgs& a, std::ostream& out, std::ostream& err);

// `gyrocal validate --station S --procedure P [--json] [--plugins DIR]`: a dry run; exit 2 on
// any error.
struct ValidateArgs {
    std::string station;
    std::string procedure;
    std::optional<std::string> plugins;
    bool json = false;
};
int validate_command(const ValidateArgs& a, std::ostream& out, std::ostream& err);

}  // namespace gyrocal::cli
