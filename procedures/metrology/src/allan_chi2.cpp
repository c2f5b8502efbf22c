// The χ² quantile behind the Allan deviation's 68 % interval (issue 27, IEEE 952 C.2.2), for
// the non-integer degrees of freedom Howe's EDF gives. Debian 12 here has no Boost.Math, so it
// is the inverse of the regularized lower incomplete gamma function P(ν/2, x/2), written out.

#include <cmath>
#include <limits>
#include <stdexcept>

#include "gyrocal/metrology/allan.hpp"

namespace gyrocal::metrology {

namespace {

constexpr double kEps = 1e-16;
constexpr int kMaxTerms = 100'000'000;

// ln of Γ(a)'s integrand weight: −x + a ln x − ln Γ(a).
double log_prefactor(double a, double x) {
    return -x + a * std::log(x) - std::lgamma(a);
}

// P(a, x) by its series (x < a + 1): e^{−x} x^a / Γ(a) · Σ xⁿ / (a (a+1) … (a+n)).
double gamma_p_series(double a, double x) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < kMaxTerms; ++n) {
        term *= x / (a + n);
        sum += term;
        if (term < sum * kEps) {
            break;
        }
    }
    return sum * std::exp(log_prefactor(a, x));
}

// Q(a, x) = 1 − P(a, x) by its continued fraction (x ≥ a + 1), modified Lentz.
double gamma_q_fraction(double a, double x) {
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a;
    double c = 1.0 / kTiny;
    double d = 1.0 / b;
    double h = d;
    for (int i = 1; i < kMaxTerms; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < kTiny) {
            d = kTiny;
        }
        c = b + an / c;
        if (std::abs(c) < kTiny) {
            c = kTiny;
        }
        d = 1.0 / d;
        const double delta = d * c;
        h *= delta;
        if (std::abs(delta - 1.0) < kEps) {
            break;
        }
    }
    return std::exp(log_prefactor(a, x)) * h;
}

double gamma_p(double a, double x) {
    if (x <= 0.0) {
        return 0.0;
    }
    return x < a + 1.0 ? gamma_p_series(a, x) : 1.0 - gamma_q_fraction(a, x);
}

}  // namespace

double chi_square_quantile(double p, double nu) {
    if (!(p > 0.0 && p < 1.0) || !(nu > 0.0) || !std::isfinite(nu)) {
        throw std::invalid_argument("chi_square_quantile: needs 0 < p < 1 and nu > 0");
    }
    // Solve P(a, y) = p for y = x / 2, a = ν / 2: a bracket [lo, hi] kept by bisection, and
    // Newton's steps (dP/dy = e^{−y} y^{a−1} / Γ(a)) wherever they stay inside it.
    const double a = 0.5 * nu;
    double lo = 0.0;
    double hi = std::max(1.0, a);
    while (gamma_p(a, hi) < p) {
        lo = hi;
        hi *= 2.0;
    }
    double y = 0.5 * (lo + hi);
    for (int i = 0; i < 400; ++i) {
        const double f = gamma_p(a, y) - p;
        if (f < 0.0) {
            lo = y;
        } else {
            hi = y;
        }
        const double density = std::exp(log_prefactor(a, y) - std::log(y));
        double next = density > 0.0 ? y - f / density : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) {
            next = 0.5 * (lo + hi);
        }
        if (std::abs(next - y) <= 1e-14 * y || hi - lo <= 1e-15 * hi) {
            y = next;
            break;
        }
        y = next;
    }
    return 2.0 * y;
}

}  // namespace gyrocal::metrology
