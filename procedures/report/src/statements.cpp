#include "statements.hpp"

#include <cstdio>
#include <optional>

#include "format.hpp"
#include "gyrocal/metrology/rounding.hpp"
#include "gyrocal/report/certificate_data.hpp"

namespace gyrocal::report::detail {

std::string consistency_text(const analysis::ConsistencyOutcome& c) {
    if (!c.u_percent) {
        return fmt("%.3g %%", c.value());
    }
    // U to two significant digits, rounded up (JJF 1059.1 §5.3.8), and the result to its last
    // digit; below U the value is noise and is not printed (JSON keeps it).
    const double expanded = metrology::round_up_significant(c.k * *c.u_percent, 2);
    const std::string u_text = fmt("U = %.2g %%", expanded) + fmt(", k = %g", c.k);
    if (c.below_resolution) {
        return "below resolution (" + u_text + ")";
    }
    const int decimals = decimals_for(metrology::last_digit_quantum(expanded, 2));
    return fixed(c.value(), decimals) + " %  (" + u_text + ")";
}

std::string u_statement(const analysis::UncertaintyOutcome& u) {
    std::string s = "U = " + fixed(u.u_reported, decimals_for(u.quantum)) + "″";
    if (u.u_from_monte_carlo && u.monte_carlo) {
        return s +
               fmt(" (the Monte Carlo's %.0f %% interval; the GUM's k = ",
                   u.monte_carlo->probability * 100.0) +
               fmt("%.3g interval did not validate)", u.expanded.k);
    }
    s += ", k = " + fmt("%.3g", u.expanded.k);
    if (u.expanded.probability) {
        s += fmt(" (p = %.2f", *u.expanded.probability) +
             (std::isfinite(u.expanded.nu_eff) ? fmt(", ν_eff = %.1f)", u.expanded.nu_eff)
                                               : std::string{", ν_eff = ∞)"});
    }
    return s;
}

std::string monte_carlo_text(const analysis::UncertaintyOutcome& u) {
    if (!u.monte_carlo || !u.validation) {
        return "Monte Carlo (JCGM 101): not run (" + u.monte_carlo_note + ")";
    }
    const auto& m = *u.monte_carlo;
    const auto& v = *u.validation;
    char seed[32];
    std::snprintf(seed, sizeof seed, "%#llx", static_cast<unsigned long long>(m.seed));
    // Issue 23.3: the shortest interval only when it met the stopping rule.
    const std::string shortest = m.shortest_converged ? fmt("shortest [%.4f″, ", m.shortest.low) +
                                                            fmt("%.4f″]; ", m.shortest.high)
                                                      : std::string{};
    std::string s = fmt("Monte Carlo (JCGM 101): %.0f %% intervals ", m.probability * 100.0) +
                    fmt("symmetric [%.4f″, ", m.symmetric.low) + fmt("%.4f″], ", m.symmetric.high) +
                    fmt("centred ±%.4f″, ", m.centred_half_width) + shortest +
                    fmt("u(y) = %.4f″; ", m.standard_uncertainty) +
                    fmt("%.0f trials, seed ", static_cast<double>(m.trials)) + seed +
                    (m.converged ? "" : " (trial cap reached before the tolerance)") + ".\n";
    if (v.validated) {
        s += fmt("GUM interval validated: endpoints within %.4f″ and ", v.d_low) +
             fmt("%.4f″ of the Monte Carlo's, δ = ", v.d_high) +
             fmt("%.4f″ (JCGM 101 8).", v.tolerance);
    } else {
        s += fmt("GUM interval not validated: endpoints differ by %.4f″ and ", v.d_low) +
             fmt("%.4f″, beyond δ = ", v.d_high) + fmt("%.4f″ (JCGM 101 8); ", v.tolerance) +
             "U is the half-width of the Monte Carlo's interval centred on the value.";
    }
    return s;
}

Bilingual standard_traceability(const StandardUsed& standard, const LaboratoryIdentity& lab) {
    const std::string& own = standard.role == "turntable"     ? lab.traceability_turntable
                             : standard.role == "trigger"     ? lab.traceability_trigger
                             : standard.role == "environment" ? lab.traceability_environment
                                                              : std::string{};
    if (!own.empty()) {
        return {own, own};
    }
    const std::string cert =
        standard.certificate.empty() ? std::string{} : " " + standard.certificate;
    if (standard.role == "turntable") {
        return {"平面角：经校准证书" + cert +
                    "溯源至国家平面角计量基准（JJG 2057 平面角计量器具检定系统表）",
                "plane angle: through its calibration certificate" + cert +
                    " to the national standard of plane angle (JJG 2057)"};
    }
    if (standard.role == "trigger") {
        return {"时间间隔：经校准证书" + cert + "溯源至国家时间频率计量基准",
                "time interval: through its calibration certificate" + cert +
                    " to the national standard of time and frequency"};
    }
    if (standard.role == "environment") {
        return {"温度和相对湿度：经校准证书" + cert + "溯源至国家温度和湿度计量基准",
                "temperature and relative humidity: through its calibration certificate" + cert +
                    " to the national standards of temperature and of humidity"};
    }
    return {"经校准证书" + cert + "溯源", "through its calibration certificate" + cert};
}

std::optional<Bilingual> recalibration_text(const CertificateInput& in) {
    if (!in.recalibration) {
        return std::nullopt;
    }
    const std::string n = std::to_string(in.recalibration->months);
    const bool session = in.recalibration->agreed_in == "session";
    return Bilingual{"复校时间间隔（与委托方约定" +
                         std::string{session ? "，见本次会话" : "，见实验室文件"} + "）：" + n +
                         " 个月。",
                     "Recalibration interval, as agreed with the customer (recorded in the " +
                         (session ? std::string{"session"} : std::string{"laboratory file"}) +
                         "): " + n + " months."};
}

std::string conformity_text(const analysis::AnalysisResult::Conformity& c) {
    const auto& s = c.statement;
    std::string verdict{metrology::to_string(s.verdict)};
    if (s.verdict == metrology::Verdict::undecided) {
        verdict += s.within_limits ? " (within the limits, but closer to one than U)"
                                   : " (beyond the limits, but closer to one than U)";
    }
    std::string text = c.item + " " + c.limit_text + ": " + verdict + "; " +
                       std::string{metrology::decision_rule_statement(s.rule)} +
                       fmt("; probability of conformance %.3g", s.probability_of_conformance);
    if (s.false_acceptance) {
        text += fmt(", of false acceptance %.2g", *s.false_acceptance);
    }
    return text;
}

}  // namespace gyrocal::report::detail
