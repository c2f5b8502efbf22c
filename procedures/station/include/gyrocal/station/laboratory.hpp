#pragma once
// The laboratory model: the laboratory file (docs/certificate.md "Laboratory file") read once and
// parsed once into one value, for the certificate's issuer (17025 7.8.2.1 b), its numbering and its
// signatories (7.8.2.1 o). A session snapshots the text at start, as it does the station's.
//
//   laboratory:
//     name: Example Metrology Laboratory       required
//     address: 1 Example Road, Beijing
//     accreditation: CNAS L0000
//     traceability: …                          the statement; absent: the station's default
//     certificate_number: "GC-{year}-{serial:4}"
//     recalibration_interval_months: 12        agreed with the customers; absent: none stated
//   traceability:                              each standard's chain, by its station role
//     turntable: …                             absent: its quantity's national standard
//     trigger: …
//     environment: …
//   signatories:                               who may issue a certificate
//     - { name: Li Wei, function: technical manager }
//
// certificate_number: text with {year} (the issue date's) and {serial} (the journal's n-th
// issued certificate), {serial:N} zero-padded to N digits (1–9); {serial} is required.
// An unknown key, a wrong type, a missing name, a text over 256 bytes (traceability: 2,000),
// a control character, more than 64 signatories or a signatory named twice is an error at
// file:line:column with its key.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/station/laboratory_identity.hpp"

namespace gyrocal::station {

struct Laboratory {
    std::string file;
    std::string text;    // exactly the bytes parsed: what a session snapshots
    std::string sha256;  // of `text`
    LaboratoryIdentity identity;
    std::string number_format = "{serial:6}";
    std::vector<Signatory> signatories;

    // The signatory of that name; nullopt when the laboratory lists none so named.
    std::optional<Signatory> signatory(const std::string& name) const;
    // The certificate number for the n-th issued certificate in `year`.
    std::string certificate_number(std::int64_t serial, int year) const;
};

inline constexpr std::size_t kLaboratoryTextMax = 256;
inline constexpr std::size_t kTraceabilityMax = 2000;
inline constexpr std::size_t kSignatoriesMax = 64;

// Parses and checks a laboratory file's text; throws InputError with every problem.
Laboratory parse_laboratory(std::string text, std::string file);
// read_yaml_text (an unreadable file is an error naming it), then parse_laboratory.
Laboratory load_laboratory(const std::filesystem::path& path);

}  // namespace gyrocal::station
