#pragma once
// Number formatting shared by the Appendix B text table and the certificate, so that both show
// the same figures: deviations at the resolution of their uncertainty, reported uncertainties
// as rounded up (analysis::UncertaintyOutcome), the other items to three significant digits.

#include <cmath>
#include <cstdio>
#include <string>

namespace gyrocal::report::detail {

inline constexpr const char* kNotMeasured = "not measured";

// printf-style formatting of one double.
inline std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

// Decimal places that show a value on the grid of `quantum` (0.01 → 2).
inline int decimals_for(double quantum) {
    if (!(quantum > 0.0) || quantum >= 1.0) {
        return 0;
    }
    return static_cast<int>(std::lround(-std::log10(quantum)));
}

inline std::string fixed(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
    return buf;
}

// A rate condition as the certificate writes it: "60 °/s".
inline std::string condition_text(double rate_deg_s) {
    return fmt("%g °/s", rate_deg_s);
}

}  // namespace gyrocal::report::detail
