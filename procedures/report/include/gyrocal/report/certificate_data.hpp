#pragma once
// What a calibration certificate states, as one value that both of its renderings take: the
// PDF for people (certificate_pdf.hpp) and the Digital Calibration Certificate for machines
// (dcc_xml.hpp). ISO/IEC 17025:2017 7.8.2 (common content) and 7.8.4 (calibration
// certificates) list what must be there; the specification's Appendix B the inner page.
//
// Every field is text as it is to be printed (dates ISO 8601, YYYY-MM-DD), or a value the
// renderers format themselves; an empty text is printed as "not stated".

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/station/laboratory_identity.hpp"

namespace gyrocal::report {

// Which languages the labels are in: both (the default), or one. The specification is Chinese
// and its Appendix B is Chinese; an English reader gets the same page.
enum class Language { zh_en, zh, en };
const char* to_string(Language language);  // "zh-en", "zh", "en"
std::optional<Language> parse_language(const std::string& text);

// The laboratory that issues the certificate and its signatories: the laboratory model's.
using station::LaboratoryIdentity;
using station::Signatory;

struct CustomerIdentity {
    std::string name;
    std::string address;
};

// A reference standard or piece of measuring equipment the session used (17025 7.8.4.1 and
// 6.5): the turntable (clause 6.1), the trigger timer, the environment sensor (clause 6.2).
struct StandardUsed {
    std::string role;  // "turntable", "trigger", "environment"
    std::string name;  // what it is, in words, e.g. "low-speed turntable (clause 6.1)"
    std::string manufacturer;
    std::string model;
    std::string serial;
    std::string certificate;    // its own calibration certificate's number
    std::string calibrated_by;  // the body that calibrated it
    std::string due;            // its calibration is due on this date
};

// Why the session ran although a rule would have stopped it: today, a standard past its due
// date, run with `--override REASON`. Journalled at start and printed on page 1.
struct OverrideRecord {
    std::string what;  // "turntable ACME T-1 serial 42 was due 2026-01-31"
    std::string reason;
    std::string by;  // the operator who gave it
};

// Draft or issued (17025 7.8.8): a finished session's certificate is a draft until a signatory
// issues it; issuing gives it its number and freezes it. A correction is a new certificate
// that names the one it replaces.
struct CertificateStatus {
    bool issued = false;
    std::string number;      // the laboratory's certificate number; empty for a draft
    std::string issue_date;  // YYYY-MM-DD; empty for a draft
    Signatory signatory;     // who issued it
    std::string replaces;    // the number of the certificate this one replaces; empty: none
    std::string correction;  // "amendment" or "substitution" when it replaces one
    std::string correction_reason;
};

struct CertificateIdentity {
    std::string session_id;
    std::string instrument_manufacturer;
    std::string instrument_model;
    std::string instrument_serial;
    std::string station_name;
    std::string place;  // where it was calibrated: the station's location, else the lab's
    std::string operator_name;
    std::string date;               // the document's date: the issue date, or the draft's
    std::string calibration_first;  // the date of the first reading
    std::string calibration_last;   // the date of the last reading
    std::string procedure;
    std::string procedure_hash;  // "sha256:…" of the procedure files as compiled
    std::string raw_sha256;      // of raw.csv's bytes, 64 hex digits
    std::string software;        // "gyrocal 0.3.0"
    // The station key that signs the journal's record of the session (issue 30 item 2): SHA-256
    // of its raw Ed25519 public key, 64 hex digits; empty: the record is not signed, and the
    // certificate says nothing of a key.
    std::string station_key_fingerprint;
};

// Environment during the session; an absent bound is printed as "not recorded".
struct CertificateConditions {
    std::optional<double> temperature_min_c;
    std::optional<double> temperature_max_c;
    std::optional<double> humidity_min_pct;
    std::optional<double> humidity_max_pct;
};

// A recalibration interval the certificate states: only one agreed with the customer
// (ISO/IEC 17025 7.8.4.3), with where the agreement is recorded.
struct RecalibrationAgreement {
    int months = 12;
    std::string agreed_in;  // "laboratory file" or "session"
};

// "SHA256:1a2b3c4d 5e6f…", a station key's fingerprint in eight groups of eight hex digits, as
// `gyrocal key show` prints it (journal::grouped_fingerprint; the report does not depend on
// the journal).
std::string grouped_key_fingerprint(std::string_view hex);

struct CertificateInput {
    Language language = Language::zh_en;
    CertificateStatus status;
    LaboratoryIdentity laboratory;
    CustomerIdentity customer;
    CertificateIdentity identity;
    CertificateConditions conditions;
    std::vector<StandardUsed> standards;
    std::vector<OverrideRecord> overrides;
    std::optional<RecalibrationAgreement> recalibration;  // absent: no interval is stated
    std::vector<double> rates_deg_s;     // the rates the readings were taken at, ascending
    std::vector<std::string> pointings;  // the pointings, in the order first used
    const analysis::AnalysisResult* result = nullptr;  // required
    const analysis::RawDataSet* raw = nullptr;         // for the Bs, Cv and Cg plots; optional
};

// The specification the calibration follows, as its title page designates it (a draft: its
// number is not yet assigned).
inline constexpr const char* kSpecificationZh = "JJF XXX-XXX《光学陀螺测角仪校准规范》";
inline constexpr const char* kSpecificationEn =
    "JJF XXX-XXX, Calibration Specification for Optical Gyro Goniometers (draft)";

}  // namespace gyrocal::report
