// Issue 23.3, "What it must show": the reported U and the GUM verdict do not depend on the
// Monte Carlo's seed. The run that decides converges at δ/5 (JCGM 101 8.2) and U is the
// p-quantile of |y − ŷ| of the converged distribution, so Appendix A's inputs and the demo
// campaign's budget give one U over many seeds, and that U is the exact 97.5 % point of the
// budget's own PDF, rounded by the rule (JJF 1059.1 §5.3.8: two significant digits, up).
//
// The exact point is computed here independently of the code under test: the density of
// Δ = Σ uniforms + s·t_ν (JCGM 101 6.4.2 and 6.4.9) by numerical convolution on a fine grid,
// then its distribution function solved for 0.975 (the PDF is symmetric about 0, so that is
// also the 95 % point of |Δ|).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/metrology/appendix_a.hpp"

namespace gyrocal::analysis {
namespace {

// The 97.5 % point of Δ = Σᵢ U(−aᵢ, aᵢ) + s·t_ν. The grid has step h over ±L; the t density
// is sampled, then each uniform is applied as a moving average, g ← (G(x + a) − G(x − a))/2a
// with G the running integral of g (trapezoids, linear between nodes), so that no a need be
// a multiple of h.
double exact_upper_point(const std::vector<double>& uniform_half_widths, double s, double nu,
                         double p = 0.975) {
    double reach = 30.0 * s;
    for (const double a : uniform_half_widths) {
        reach += a;
    }
    const double h = 2e-5;
    const auto n = static_cast<std::size_t>(std::ceil(2.0 * reach / h)) + 1;
    const auto x_of = [&](std::size_t i) { return -reach + h * static_cast<double>(i); };
    // Student's t_ν density, scaled by s: f(x) = c·(1 + (x/s)²/ν)^(−(ν+1)/2)/s.
    const double c = std::exp(std::lgamma((nu + 1.0) / 2.0) - std::lgamma(nu / 2.0)) /
                     std::sqrt(nu * std::numbers::pi);
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double t = x_of(i) / s;
        g[i] = c * std::pow(1.0 + t * t / nu, -(nu + 1.0) / 2.0) / s;
    }
    const auto running_integral = [&](const std::vector<double>& f) {
        std::vector<double> big(n, 0.0);
        for (std::size_t i = 1; i < n; ++i) {
            big[i] = big[i - 1] + 0.5 * h * (f[i - 1] + f[i]);
        }
        return big;
    };
    const auto at = [&](const std::vector<double>& big, double x) {
        const double pos = (x + reach) / h;
        if (pos <= 0.0) {
            return 0.0;
        }
        if (pos >= static_cast<double>(n - 1)) {
            return big[n - 1];
        }
        const auto i = static_cast<std::size_t>(pos);
        const double frac = pos - static_cast<double>(i);
        return big[i] + frac * (big[i + 1] - big[i]);
    };
    for (const double a : uniform_half_widths) {
        const std::vector<double> big = running_integral(g);
        for (std::size_t i = 0; i < n; ++i) {
            g[i] = (at(big, x_of(i) + a) - at(big, x_of(i) - a)) / (2.0 * a);
        }
    }
    std::vector<double> big = running_integral(g);
    const double total = big[n - 1];  // 1 up to the grid's truncation and trapezoid error
    for (std::size_t i = 1; i < n; ++i) {
        if (big[i] / total >= p) {
            const double f0 = big[i - 1] / total;
            const double f1 = big[i] / total;
            return x_of(i - 1) + h * (p - f0) / (f1 - f0);
        }
    }
    return reach;
}

TEST(MonteCarloSeed, convolution_reproduces_the_appendix_a_figure) {
    // The check of the check: Appendix A's budget (uniforms 0.10, 0.08, 0.15″; 0.09″·t₉) has
    // its 97.5 % point at 0.2973279″ (mpmath, 30 digits; monte_carlo_test); a normal of the
    // same u(y) would give 0.2997″.
    EXPECT_NEAR(exact_upper_point({0.10, 0.08, 0.15}, 0.09, 9.0), 0.2973279, 2e-6);
}

TEST(MonteCarloSeed, appendix_a_seeds_1_to_20_report_one_u_and_one_verdict) {
    metrology::AppendixAInputs in;  // MPE 0.10″, ψ = 0.1°, 0.005 °/h over 30 s
    in.repeatability_arcsec = 0.09;
    in.repeats = 10;
    const auto budget = metrology::appendix_a_budget(in);
    // Exact: 0.2973279″ → 0.30″. The GUM's U = 2·0.1451436 = 0.2902872″, d = 0.0070407″
    // against δ = 0.005″ (u_c = 0.15 = 15·10⁻²): not validated, so U is the Monte Carlo's.
    const double exact = exact_upper_point({0.10, 0.08, 0.15}, 0.09, 9.0);
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
        SCOPED_TRACE(seed);
        const auto u = report_uncertainty(budget, metrology::Coverage::fixed(2.0), seed);
        ASSERT_TRUE(u.monte_carlo && u.validation);
        EXPECT_EQ(u.monte_carlo->seed, seed);
        EXPECT_TRUE(u.monte_carlo->converged);
        // δ/5 (JCGM 101 8.2): u(y) = 0.1529 → 0.15 → δ = 0.005″, ×0.2.
        EXPECT_DOUBLE_EQ(u.monte_carlo->tolerance, 0.001);
        EXPECT_FALSE(u.validation->validated);
        EXPECT_DOUBLE_EQ(u.validation->tolerance, 0.005);
        EXPECT_NEAR(u.validation->d_low, 0.0070407, 0.002);
        EXPECT_NEAR(u.validation->d_high, 0.0070407, 0.002);
        EXPECT_TRUE(u.u_from_monte_carlo);
        EXPECT_NEAR(u.monte_carlo->centred_half_width, exact, 2.0 * u.monte_carlo->tolerance);
        EXPECT_DOUBLE_EQ(u.u_reported, 0.30);
    }
}

// The demo campaign's budget (scripts/demo: `gyrocal run --station config/sim.yaml
// --procedure procedures/clause7/full.yaml`, then `gyrocal analyze raw.csv --station
// config/sim.yaml --json`; results.json's uncertainty.components on 2026-12-24): the station's
// MPE 0.10″ and tilt bound 0.08″, the 0.005 °/h drift and the tilt-coupled Earth rate
// 0.02011″/s over the largest read delay, 8.952 s, and the session's R with ten repeats.
metrology::UncertaintyBudget demo_budget() {
    const auto uniform = [](const char* name, double a) {
        return metrology::UncertaintyComponent{name,
                                               "demo campaign",
                                               metrology::EvaluationType::B,
                                               metrology::Distribution::uniform,
                                               a,
                                               1.0,
                                               metrology::kInfiniteDof};
    };
    metrology::UncertaintyBudget b;
    b.measurand = "angular position deviation E";
    b.unit = "arcsec";
    b.components = {uniform("u(p)", 0.10), uniform("u(θψ)", 0.08), uniform("u(θz)", 0.04476),
                    uniform("u(θE)", 0.18002376050579277),
                    metrology::UncertaintyComponent{
                        "u(r)", "demo campaign", metrology::EvaluationType::A,
                        metrology::Distribution::normal, 0.12620147659338854, 1.0, 9.0}};
    return b;
}

TEST(MonteCarloSeed, demo_campaign_seeds_1_to_5_report_the_exact_point_rounded_up) {
    const double exact =
        exact_upper_point({0.10, 0.08, 0.04476, 0.18002376050579277}, 0.12620147659338854, 9.0);
    // 0.377556″ (the "0.3775″"). Rounded by the rule (two significant digits, up;
    // for a value in [0.1, 1) that is up to the next 0.01″): 0.38″, where max(−y_low, y_high)
    // gave 0.39″.
    EXPECT_NEAR(exact, 0.377556, 1e-5);
    const double rounded = std::ceil(exact * 100.0) / 100.0;
    EXPECT_DOUBLE_EQ(rounded, 0.38);
    const auto budget = demo_budget();
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        SCOPED_TRACE(seed);
        const auto u = report_uncertainty(budget, metrology::Coverage::fixed(2.0), seed);
        ASSERT_TRUE(u.monte_carlo && u.validation);
        EXPECT_TRUE(u.monte_carlo->converged);
        EXPECT_FALSE(u.validation->validated);  // GUM 2·0.18128 = 0.3626″, 0.015″ short
        EXPECT_TRUE(u.u_from_monte_carlo);
        EXPECT_NEAR(u.monte_carlo->centred_half_width, exact, 2.0 * u.monte_carlo->tolerance);
        EXPECT_DOUBLE_EQ(u.u_reported, rounded);
    }
}

}  // namespace
}  // namespace gyrocal::analysis
