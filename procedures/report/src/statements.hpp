#pragma once
// Statements shared by the Appendix B text table and the certificate, so both say the same:
// the Monte Carlo beside the budget, a consistency result against its uncertainty, and the
// budget's note on positioning.

#include <optional>
#include <string>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::station {
struct LaboratoryIdentity;  // laboratory_identity.hpp; report::LaboratoryIdentity names it
}  // namespace gyrocal::station

namespace gyrocal::report {
// certificate_data.hpp; declared only, so that a file naming results::Language sees no other.
struct StandardUsed;
using LaboratoryIdentity = station::LaboratoryIdentity;
struct CertificateInput;
}  // namespace gyrocal::report

namespace gyrocal::report::detail {

// Issue 11.8: what u(p) and u(r) hold of the turntable's positioning.
inline constexpr const char* kPositioningStatement =
    "u(p) is the standard's systematic positioning error (its MPE); the random positioning of "
    "the stops is inside u(r), which the repeated runs measure.";

// "0.00117 %  (U = 0.00072 %, k = 2)", or "below resolution (…)" when the value lies under
// its expanded uncertainty (issue 11.6); the bare value when no uncertainty was evaluated.
std::string consistency_text(const analysis::ConsistencyOutcome& c);

// "U = 0.30″, k = 2" (with p and ν_eff under Welch–Satterthwaite), or, when the GUM interval
// failed its validation, "U = 0.30″ (the Monte Carlo's 95 % interval …)": a U taken from the
// Monte Carlo has no coverage factor.
std::string u_statement(const analysis::UncertaintyOutcome& u);

// The Monte Carlo's intervals, trials and seed, and the verdict of the GUM's validation
// (JCGM 101 8), on two lines; or why it did not run.
std::string monte_carlo_text(const analysis::UncertaintyOutcome& u);

// "E ±1″: pass (guarded acceptance, w = U = 0.30″); probability of false acceptance 4.3e-04",
// one line per statement (issue 11, conformity).
std::string conformity_text(const analysis::AnalysisResult::Conformity& c);

// A text in both of the certificate's languages.
struct Bilingual {
    std::string zh;
    std::string en;
};

// 17025 6.5 and 7.8.4.1 c): how one standard is traceable, each by its own chain. The
// laboratory file's chain for the standard's role when it gives one; else the national
// standard of the quantity the standard realises: plane angle (JJG 2057) for the turntable
// only, time interval for the trigger timer, temperature and humidity for the environment
// sensor (clause 6).
Bilingual standard_traceability(const StandardUsed& standard, const LaboratoryIdentity& lab);

// The recalibration interval agreed with the customer (17025 7.8.4.3; clause 9 leaves the
// interval to the user), or nothing when none was agreed.
std::optional<Bilingual> recalibration_text(const CertificateInput& in);

}  // namespace gyrocal::report::detail
