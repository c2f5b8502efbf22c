#pragma once
// Who issues a certificate and who may sign it, as the laboratory file states them (docs/certificate.md
// "Laboratory file"; 17025 7.8.2.1 b and o). The laboratory model (laboratory.hpp) parses them;
// the certificate (report/certificate_data.hpp) prints them. They live here, with the model,
// so that the station does not depend on the report library (issue 29 item 3).

#include <optional>
#include <string>

namespace gyrocal::station {

struct Signatory {
    std::string name;
    std::string function;  // e.g. "technical manager"
};

// The laboratory that issues the certificate.
struct LaboratoryIdentity {
    std::string name;
    std::string address;
    std::string accreditation;  // e.g. "CNAS L0000 (ISO/IEC 17025)"; empty: not accredited
    std::string traceability;   // the traceability statement; empty: the station's default
    // Each standard's own traceability chain, by its role in the station file (turntable,
    // trigger, environment); a role without one gets the chain of its quantity
    // (report::standard_traceability): plane angle for the turntable alone (JJG 2057).
    std::string traceability_turntable;
    std::string traceability_trigger;
    std::string traceability_environment;
    // A recalibration interval agreed with the customers (ISO/IEC 17025 7.8.4.3; clause 9
    // leaves it to the user); absent: the certificate recommends none.
    std::optional<int> recalibration_interval_months;
};

}  // namespace gyrocal::station
