#pragma once
// A finished session's outputs, made one way for `gyrocal run` and for the daemon: raw.csv
// (every reading), results.json (the analysis and the session's identity) and the
// certificate (Appendix B, PDF). Both callers hand in the readings, flags and conditions they
// hold (the runner's, or the journal's), so the same readings give byte-identical files, and
// the station and procedure as they were when the session began (the daemon: the journal's
// snapshots), never the files as they are now.
//
// A library of procedures/ (issue 29.3): `gyrocal run` and `analyze` link it without the
// daemon's session library; the daemon's record_outputs (which reads the journal) builds on it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/engine/plan.hpp"
#include "gyrocal/report/certificate_data.hpp"
#include "gyrocal/runner/runner.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::outputs {

struct SessionIdentity {
    std::string id;
    std::string instrument_model = "unknown";
    std::string instrument_serial = "unknown";
    std::string operator_name = "unknown";
    std::string date;  // YYYY-MM-DD (UTC): the certificate's date and the PDF's creation date
};

// What the certificate says beyond the measurement (17025 7.8.2 and 7.8.4): who issues it, for
// whom, in which language, whether it is issued yet, and the rules overridden at start.
struct CertificateContext {
    report::Language language = report::Language::zh_en;
    const station::Laboratory* laboratory = nullptr;  // null: no laboratory file
    report::CustomerIdentity customer;
    std::string instrument_manufacturer;
    std::vector<report::OverrideRecord> overrides;
    // A recalibration interval this session agreed with the customer; absent: the laboratory
    // file's, if any (17025 7.8.4.3: none is stated unless agreed).
    std::optional<int> recalibration_interval_months;
    report::CertificateStatus status;  // a draft unless issued
    std::string calibration_first;     // YYYY-MM-DD; empty: the identity's date
    std::string calibration_last;
    // The station key's fingerprint (journal::StationKey::fingerprint), printed on the
    // certificate and in the DCC; empty: none (issue 30 item 2).
    std::string station_key_fingerprint;
};

struct OutputsInput {
    const engine::Plan* plan = nullptr;
    // The station the session ran on: its Type B inputs, identity and SHA-256.
    const station::Station* station = nullptr;
    std::string procedure_text;  // the plan's files as compiled: what the SHA-256 is taken over
    SessionIdentity identity;
    CertificateContext certificate;
    std::vector<analysis::RawReading> readings;  // in plan order
    std::vector<analysis::Flag> flags;           // raised while measuring; repeats are dropped
    // A static record to analyse for the Allan deviation (issue 27), or null.
    decltype(analysis::AnalysisOptions::static_record) static_record;
    runner::Conditions conditions;
    bool virtual_clock = false;
    double station_time_s = 0.0;
};

struct Outputs {
    std::string raw_csv;
    std::string results_json;  // pretty-printed, with a trailing newline
    std::vector<std::uint8_t> certificate_pdf;
    std::string certificate_xml;  // the DCC (report/dcc_xml.hpp), the PDF embedded
    analysis::AnalysisResult analysed;
};

// The concatenated text of the plan's files (what the procedure's SHA-256 is taken over), read
// now. Throws InputError naming a file that cannot be read (read_yaml_text).
std::string procedure_text(const engine::Plan& plan);

// raw.csv's text: a comment naming the session and the procedure, the header, then every
// reading in order (the `gyrocal analyze` format). The outputs' raw_csv, and what a session
// that made no results leaves.
std::string raw_csv(const std::string& session_id, const engine::Plan& plan,
                    const std::vector<analysis::RawReading>& readings);

// Analyses the readings of the items the plan lists (all of them when it lists none), the
// others left out and recorded (code readings_not_analysed), and draws the certificate.
// Throws InputError at raw.csv's rows (raw.csv:LINE) when a listed item cannot be formed from
// them. Errors: the PDF (Errc::io); a text the DCC cannot carry (Errc::invalid_argument,
// naming the field).
Result<Outputs> make_outputs(const OutputsInput& in);

// The station's standards as the certificate lists them (its turntable, trigger timer and
// environment sensor, each with what the station file states of it).
std::vector<report::StandardUsed> standards_used(const station::Station& station);

// "gyrocal 0.3.0": the software and version the outputs record (project(VERSION)).
std::string software_version();

// Today's date, UTC, YYYY-MM-DD.
std::string utc_date();

}  // namespace gyrocal::outputs
