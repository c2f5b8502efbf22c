// Two-sided Student's t quantiles for the coverage factor k_p = t_p(ν_eff) (JJF 1059.1 §4.6).
// The t distribution's CDF comes from the regularised incomplete beta function, evaluated by
// its continued fraction (modified Lentz); the quantile by bisection, which is ample for a
// coverage factor reported to three digits and never fails to converge.

#include <cmath>
#include <limits>
#include <stdexcept>

#include "gyrocal/metrology/uncertainty.hpp"

namespace gyrocal::metrology {

namespace {

constexpr double kTiny = 1e-300;
constexpr double kEps = 1e-15;
constexpr int kMaxIterations = 500;

// Continued fraction of the incomplete beta function.
double beta_continued_fraction(double a, double b, double x) {
    const double qab = a + b;
    const double qap = a + 1.0;
    const double qam = a - 1.0;
    double c = 1.0;
    double d = 1.0 - qab * x / qap;
    if (std::abs(d) < kTiny) {
        d = kTiny;
    }
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m <= kMaxIterations; ++m) {
        const double md = m;
        const double m2 = 2.0 * md;
        double aa = md * (b - md) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = std::abs(d) < kTiny ? kTiny : d;
        c = 1.0 + aa / c;
        c = std::abs(c) < kTiny ? kTiny : c;
        d = 1.0 / d;
        h *= d * c;
        aa = -(a + md) * (qab + md) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = std::abs(d) < kTiny ? kTiny : d;
        c = 1.0 + aa / c;
        c = std::abs(c) < kTiny ? kTiny : c;
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < kEps) {
            break;
        }
    }
    return h;
}

// Regularised incomplete beta I_x(a, b).
double incomplete_beta(double a, double b, double x) {
    if (x <= 0.0) {
        return 0.0;
    }
    if (x >= 1.0) {
        return 1.0;
    }
    const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                  a * std::log(x) + b * std::log1p(-x));
    if (x < (a + 1.0) / (a + b + 2.0)) {
        return front * beta_continued_fraction(a, b, x) / a;
    }
    return 1.0 - front * beta_continued_fraction(b, a, 1.0 - x) / b;
}

// P(|T_ν| ≤ k) = 1 − I_{ν/(ν+k²)}(ν/2, 1/2); for ν = ∞, erf(k/√2).
double two_sided_coverage(double k, double nu) {
    if (std::isinf(nu)) {
        return std::erf(k / std::sqrt(2.0));
    }
    return 1.0 - incomplete_beta(nu / 2.0, 0.5, nu / (nu + k * k));
}

}  // namespace

double student_t_coverage_factor(double p, double nu) {
    if (!(p > 0.0 && p < 1.0)) {
        throw std::invalid_argument("coverage probability must lie in (0, 1)");
    }
    if (!(nu >= 1.0)) {
        throw std::invalid_argument("degrees of freedom must be at least 1");
    }
    double lo = 0.0;
    double hi = 1.0;
    while (two_sided_coverage(hi, nu) < p) {
        hi *= 2.0;
        if (hi > 1e12) {
            throw std::invalid_argument("coverage factor out of range");
        }
    }
    for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        if (two_sided_coverage(mid, nu) < p) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

}  // namespace gyrocal::metrology
