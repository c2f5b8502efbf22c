// Unit tests for gyrocal/metrology/uncertainty.hpp: components, combination, Welch–Satterthwaite
// and the coverage factor (JJF 1059.1, used by SPEC Appendix A).

#include "gyrocal/metrology/uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace {

using gyrocal::metrology::Coverage;
using gyrocal::metrology::Distribution;
using gyrocal::metrology::divisor;
using gyrocal::metrology::EvaluationType;
using gyrocal::metrology::expand;
using gyrocal::metrology::kInfiniteDof;
using gyrocal::metrology::student_t_coverage_factor;
using gyrocal::metrology::to_string;
using gyrocal::metrology::UncertaintyBudget;
using gyrocal::metrology::UncertaintyComponent;

UncertaintyComponent component(std::string name, EvaluationType type, Distribution distribution,
                               double half_width, double sensitivity = 1.0,
                               double dof = kInfiniteDof) {
    UncertaintyComponent c;
    c.name = std::move(name);
    c.type = type;
    c.distribution = distribution;
    c.half_width = half_width;
    c.sensitivity = sensitivity;
    c.dof = dof;
    return c;
}

UncertaintyComponent type_a(std::string name, double u, double dof, double sensitivity = 1.0) {
    return component(std::move(name), EvaluationType::A, Distribution::normal, u, sensitivity, dof);
}

UncertaintyComponent type_b_normal(std::string name, double u, double sensitivity = 1.0) {
    return component(std::move(name), EvaluationType::B, Distribution::normal, u, sensitivity);
}

// Budget figures are sums of a few squares of one- or two-digit decimals; their binary error is
// ~1e-17, so 1e-12 leaves a wide margin while rejecting any wrong formula (≥ 1e-3 off below).
constexpr double kTol = 1e-12;

TEST(Uncertainty, DivisorsOfTheDistributions) {
    // JJF 1059.1 §4.3.3.4 table 2: normal 1, uniform √3 = 1.7320508, triangular √6 = 2.4494897,
    // arcsine (U-shaped) √2 = 1.4142136.
    EXPECT_NEAR(divisor(Distribution::normal), 1.0, 1e-15);
    EXPECT_NEAR(divisor(Distribution::uniform), 1.7320508, 1e-7);
    EXPECT_NEAR(divisor(Distribution::triangular), 2.4494897, 1e-7);
    EXPECT_NEAR(divisor(Distribution::u_shaped), 1.4142136, 1e-7);
    // and exactly the square roots (closed form), not a rounded table entry:
    EXPECT_NEAR(divisor(Distribution::uniform), std::numbers::sqrt3, 1e-15);
    EXPECT_NEAR(divisor(Distribution::triangular), std::sqrt(6.0), 1e-15);
    EXPECT_NEAR(divisor(Distribution::u_shaped), std::numbers::sqrt2, 1e-15);
}

TEST(Uncertainty, ComponentStandardUncertaintyAndContribution) {
    // u(x) = a / divisor: a uniform half-width 0.3 gives 0.3/√3 = 0.1·√3 = 0.17320508.
    // Contribution |c|·u with c = −2: 2 × 0.17320508 = 0.34641016 (positive).
    const auto c = component("u(x)", EvaluationType::B, Distribution::uniform, 0.3, -2.0);
    EXPECT_NEAR(c.divisor(), std::numbers::sqrt3, 1e-15);
    EXPECT_NEAR(c.standard_uncertainty(), 0.17320508, 1e-8);
    EXPECT_NEAR(c.contribution(), 0.34641016, 1e-8);
}

TEST(Uncertainty, NamesOfTypesAndDistributionsAreDistinct) {
    EXPECT_NE(to_string(EvaluationType::A), to_string(EvaluationType::B));
    EXPECT_FALSE(to_string(EvaluationType::A).empty());
    const Distribution all[] = {Distribution::normal, Distribution::uniform,
                                Distribution::triangular, Distribution::u_shaped};
    for (const Distribution d : all) {
        EXPECT_FALSE(to_string(d).empty());
        for (const Distribution e : all) {
            if (d != e) {
                EXPECT_NE(to_string(d), to_string(e));
            }
        }
    }
}

TEST(Uncertainty, CombinedIsRootSumSquareOfContributions) {
    // JJF 1059.1 §4.4.2, uncorrelated: u_c² = Σ (cᵢ·uᵢ)².
    //   normal a = 0.2,  c = 1:      u = 0.2,        (c·u)² = 0.04
    //   triangular a = 0.6, c = 1:   u = 0.6/√6,     (c·u)² = 0.36/6 = 0.06
    //   U-shaped a = 0.2, c = 1:     u = 0.2/√2,     (c·u)² = 0.04/2 = 0.02
    //   uniform a = 0.3, c = −2:     u = 0.3/√3,     (c·u)² = 4 × 0.09/3 = 0.12
    // Σ = 0.04 + 0.06 + 0.02 + 0.12 = 0.24; u_c = √0.24 = 0.48989795.
    UncertaintyBudget budget;
    budget.components = {
        type_b_normal("a", 0.2),
        component("b", EvaluationType::B, Distribution::triangular, 0.6),
        component("c", EvaluationType::B, Distribution::u_shaped, 0.2),
        component("d", EvaluationType::B, Distribution::uniform, 0.3, -2.0),
    };
    EXPECT_NEAR(budget.combined(), std::sqrt(0.24), kTol);
    EXPECT_NEAR(budget.combined(), 0.48989795, 1e-8);
}

TEST(Uncertainty, CombinedUsesSensitivityCoefficients) {
    // c = 0.5 on u = 0.8 contributes 0.4; with 0.3 (c = 1): √(0.16 + 0.09) = √0.25 = 0.5.
    // Ignoring c would give √(0.64 + 0.09) = 0.854.
    UncertaintyBudget budget;
    budget.components = {type_b_normal("x1", 0.8, 0.5), type_b_normal("x2", 0.3)};
    EXPECT_NEAR(budget.combined(), 0.5, kTol);
    // A negative coefficient contributes the same as a positive one: (−0.5·0.8)² = 0.16.
    budget.components[0].sensitivity = -0.5;
    EXPECT_NEAR(budget.combined(), 0.5, kTol);
}

TEST(Uncertainty, SingleNegativeSensitivityGivesPositiveUc) {
    // u_c = √((−1 × 0.25)²) = 0.25, not −0.25.
    UncertaintyBudget budget;
    budget.components = {type_b_normal("p", 0.25, -1.0)};
    EXPECT_NEAR(budget.combined(), 0.25, kTol);
}

TEST(Uncertainty, WelchSatterthwaiteOneTypeA) {
    // §4.5.3.3: ν_eff = u_c⁴ / Σ (cᵢuᵢ)⁴/νᵢ. Type A 0.3 (ν = 4) with Type B 0.4 (ν = ∞):
    // u_c = 0.5, u_c⁴ = 0.0625; 0.3⁴/4 = 0.0081/4 = 0.002025; the ∞ term is 0.
    // ν_eff = 0.0625 / 0.002025 = 625/20.25 = 2500/81 = 30.864198.
    UncertaintyBudget budget;
    budget.components = {type_a("r", 0.3, 4.0), type_b_normal("p", 0.4)};
    EXPECT_NEAR(budget.effective_dof(), 2500.0 / 81.0, 1e-9);
    EXPECT_NEAR(budget.effective_dof(), 30.864198, 1e-6);
}

TEST(Uncertainty, WelchSatterthwaiteUsesSensitivity) {
    // Same as above but the Type A input is u = 0.15 with c = −2 (contribution 0.3):
    // ν_eff = 0.5⁴ / ((2·0.15)⁴/4) = 2500/81 again. Leaving c out of the denominator only would
    // give 0.0625/(0.15⁴/4) = 0.0625/0.00012656 = 493.8.
    UncertaintyBudget budget;
    budget.components = {type_a("r", 0.15, 4.0, -2.0), type_b_normal("p", 0.4)};
    EXPECT_NEAR(budget.combined(), 0.5, kTol);
    EXPECT_NEAR(budget.effective_dof(), 2500.0 / 81.0, 1e-9);
}

TEST(Uncertainty, WelchSatterthwaiteTwoTypeA) {
    // 0.3 (ν = 4) and 0.4 (ν = 8): u_c⁴ = 0.0625;
    // Σ = 0.0081/4 + 0.0256/8 = 0.002025 + 0.0032 = 0.005225;
    // ν_eff = 0.0625/0.005225 = 62500/5225 = 2500/209 = 11.961722.
    UncertaintyBudget budget;
    budget.components = {type_a("r1", 0.3, 4.0), type_a("r2", 0.4, 8.0)};
    EXPECT_NEAR(budget.effective_dof(), 2500.0 / 209.0, 1e-9);
    EXPECT_NEAR(budget.effective_dof(), 11.961722, 1e-6);
}

TEST(Uncertainty, WelchSatterthwaiteIsInfiniteForTypeBOnly) {
    // Every νᵢ = ∞: Σ (cᵢuᵢ)⁴/νᵢ = 0, ν_eff = ∞ (header contract).
    UncertaintyBudget budget;
    budget.components = {type_b_normal("p", 0.3),
                         component("t", EvaluationType::B, Distribution::uniform, 0.4)};
    EXPECT_TRUE(std::isinf(budget.effective_dof()));
    EXPECT_GT(budget.effective_dof(), 0.0);
}

TEST(Uncertainty, ExpandDefaultsToFixedKTwo) {
    // SPEC Appendix A / Appendix B footer: k = 2. u_c = √(0.3² + 0.4²) = 0.5, U = 2 × 0.5 = 1.0.
    UncertaintyBudget budget;
    budget.components = {type_b_normal("p", 0.3), type_b_normal("t", 0.4)};
    const auto e = expand(budget);
    EXPECT_NEAR(e.uc, 0.5, kTol);
    EXPECT_EQ(e.k, 2.0);
    EXPECT_NEAR(e.u_expanded, 1.0, kTol);
    EXPECT_EQ(e.method, Coverage::Method::fixed_k);
    EXPECT_FALSE(e.probability.has_value());  // only set when k came from Student's t
}

TEST(Uncertainty, ExpandWithOtherFixedK) {
    // k = 3: U = 3 × 0.5 = 1.5.
    UncertaintyBudget budget;
    budget.components = {type_b_normal("p", 0.3), type_b_normal("t", 0.4)};
    const auto e = expand(budget, Coverage::fixed(3.0));
    EXPECT_EQ(e.k, 3.0);
    EXPECT_NEAR(e.u_expanded, 1.5, kTol);
}

TEST(Uncertainty, ExpandWelchWithTenDegreesOfFreedom) {
    // Two Type A inputs of 0.3 with ν = 5 each: u_c² = 0.09 + 0.09 = 0.18, u_c = 0.3·√2
    // = 0.42426407; u_c⁴ = 0.0324; Σ = 2 × 0.0081/5 = 0.00324; ν_eff = 0.0324/0.00324 = 10.
    // k = t_0.95(10) = 2.2281 (Student's t table, two-sided 95 %);
    // U = 2.2281389 × 0.42426407 = 0.84852814 + 0.09679114 = 0.9453193.
    UncertaintyBudget budget;
    budget.components = {type_a("r1", 0.3, 5.0), type_a("r2", 0.3, 5.0)};
    const auto e = expand(budget, Coverage::welch());
    EXPECT_NEAR(e.nu_eff, 10.0, 1e-9);
    EXPECT_NEAR(e.uc, 0.3 * std::numbers::sqrt2, kTol);
    EXPECT_NEAR(e.k, 2.2281, 5e-5);
    // Tolerance: the table's ±5e-5 on k times u_c = 0.424 → ±2.2e-5 on U.
    EXPECT_NEAR(e.u_expanded, 0.9453193, 2.2e-5);
    EXPECT_NEAR(e.u_expanded, e.k * e.uc, kTol);  // U = k·u_c with the k it reports
    EXPECT_EQ(e.method, Coverage::Method::welch_satterthwaite);
    ASSERT_TRUE(e.probability.has_value());
    EXPECT_NEAR(*e.probability, 0.95, 1e-15);
}

TEST(Uncertainty, ExpandWelchAt99Percent) {
    // Same budget, p = 0.99: k = t_0.99(10) = 3.1693 (table);
    // U = 3.1693 × 0.42426407 = 1.2727922 + 0.0718279 = 1.3446201 (±5e-5 × 0.424 = ±2.2e-5).
    UncertaintyBudget budget;
    budget.components = {type_a("r1", 0.3, 5.0), type_a("r2", 0.3, 5.0)};
    const auto e = expand(budget, Coverage::welch(0.99));
    EXPECT_NEAR(e.k, 3.1693, 5e-5);
    EXPECT_NEAR(e.u_expanded, 1.3446201, 2.2e-5);
    ASSERT_TRUE(e.probability.has_value());
    EXPECT_NEAR(*e.probability, 0.99, 1e-15);
}

TEST(Uncertainty, ExpandWelchTypeBOnlyUsesNormalQuantile) {
    // ν_eff = ∞ → k = z_0.975 = 1.959964; u_c = 0.5 → U = 0.979982.
    UncertaintyBudget budget;
    budget.components = {type_b_normal("p", 0.3), type_b_normal("t", 0.4)};
    const auto e = expand(budget, Coverage::welch());
    EXPECT_TRUE(std::isinf(e.nu_eff));
    EXPECT_NEAR(e.k, 1.959964, 1e-6);
    EXPECT_NEAR(e.u_expanded, 0.979982, 1e-6);
}

TEST(Uncertainty, StudentTTableValuesAt95Percent) {
    // Two-sided p = 0.95 quantiles, t-distribution table (4 decimals; tolerance half a unit in
    // the last place, 5e-5): ν = 5: 2.5706, 9: 2.2622, 10: 2.2281, 30: 2.0423, 31: 2.0395.
    EXPECT_NEAR(student_t_coverage_factor(0.95, 5.0), 2.5706, 5e-5);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 9.0), 2.2622, 5e-5);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 10.0), 2.2281, 5e-5);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 30.0), 2.0423, 5e-5);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 31.0), 2.0395, 5e-5);
    // The three-decimal figures usually quoted (±5e-4): 12.706, 4.303, 2.571, 2.262, 2.228,
    // 2.042, 1.960.
    EXPECT_NEAR(student_t_coverage_factor(0.95, 1.0), 12.706, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 2.0), 4.303, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 5.0), 2.571, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 9.0), 2.262, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 10.0), 2.228, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, 30.0), 2.042, 5e-4);
    EXPECT_NEAR(student_t_coverage_factor(0.95, kInfiniteDof), 1.960, 5e-4);
}

TEST(Uncertainty, StudentTClosedFormsForOneAndTwoDof) {
    // ν = 1 (Cauchy): P(|t| ≤ k) = (2/π)·atan k = p → k = tan(πp/2).
    //   p = 0.95: tan(0.475π) = cot(0.025π) = 12.7062047;  p = 0.5: tan(π/4) = 1.
    EXPECT_NEAR(student_t_coverage_factor(0.95, 1.0), std::tan(0.475 * std::numbers::pi), 1e-6);
    EXPECT_NEAR(student_t_coverage_factor(0.5, 1.0), 1.0, 1e-9);
    // ν = 2: P(|t| ≤ k) = k/√(2 + k²) = p → k = p·√(2/(1 − p²)).
    //   p = 0.95: 0.95·√(2/0.0975) = 0.95 × 4.5291081 = 4.3026527;
    //   p = 0.8:  0.8·√(2/0.36) = 0.8 × 2.3570226 = 1.8856181.
    EXPECT_NEAR(student_t_coverage_factor(0.95, 2.0), 4.3026527, 1e-6);
    EXPECT_NEAR(student_t_coverage_factor(0.8, 2.0), 1.8856181, 1e-6);
}

TEST(Uncertainty, StudentTOtherProbabilities) {
    // t_0.99(10) = 3.1693 (table).
    EXPECT_NEAR(student_t_coverage_factor(0.99, 10.0), 3.1693, 5e-5);
    // Normal limit: z_0.995 = 2.575829 (table: 2.5758).
    EXPECT_NEAR(student_t_coverage_factor(0.99, kInfiniteDof), 2.575829, 1e-6);
    // p = 0.6827 (≈ 1σ): P(|Z| ≤ 1) = erf(1/√2) = 0.6826895, so k is a little above 1:
    // Δp = 0.6827 − 0.6826895 = 1.05e-5, dp/dk = 2φ(1) = 2 × 0.2419707 = 0.4839414,
    // k ≈ 1 + 1.05e-5/0.4839414 = 1.0000217.
    EXPECT_NEAR(student_t_coverage_factor(0.6827, kInfiniteDof), 1.0000217, 2e-6);
}

TEST(Uncertainty, StudentTNonIntegerDof) {
    // ν_eff is usually not an integer (header: ν may be non-integer). Cornish–Fisher expansion of
    // t in 1/ν about z = z_0.975 = 1.959964 (z² = 3.841459, z³ = 7.529121):
    //   g1 = (z³ + z)/4 = 2.372271;  g2 = (5z⁵ + 16z³ + 3z)/96 = 2.822499;
    //   g3 = (3z⁷ + 19z⁵ + 17z³ − 15z)/384 = 2.555850;  g4/ν⁴ < 2e-6 at ν ≈ 31.
    // (Check at ν = 30: 1.959964 + 0.079076 + 0.003136 + 0.000095 + 0.000002 = 2.042273, table
    // 2.0423.) At ν = 2500/81 = 30.864198: g1/ν = 0.0768614, g2/ν² = 2.822499/952.5987
    // = 0.0029629, g3/ν³ = 2.555850/29401.2 = 0.0000869, g4/ν⁴ = 0.0000018;
    // t = 1.959964 + 0.0768614 + 0.0029629 + 0.0000869 + 0.0000018 = 2.039877.
    // It must also lie strictly between t(31) = 2.0395 and t(30) = 2.0423.
    const double t = student_t_coverage_factor(0.95, 2500.0 / 81.0);
    EXPECT_NEAR(t, 2.039877, 1e-5);
    EXPECT_LT(t, student_t_coverage_factor(0.95, 30.0));
    EXPECT_GT(t, student_t_coverage_factor(0.95, 31.0));
}

TEST(Uncertainty, StudentTDecreasesWithDof) {
    // More degrees of freedom → thinner tails → smaller k, towards z = 1.959964.
    const double k5 = student_t_coverage_factor(0.95, 5.0);
    const double k55 = student_t_coverage_factor(0.95, 5.5);
    const double k6 = student_t_coverage_factor(0.95, 6.0);
    const double k1000 = student_t_coverage_factor(0.95, 1000.0);
    EXPECT_GT(k5, k55);
    EXPECT_GT(k55, k6);
    EXPECT_GT(k1000, 1.959964);
    // t_0.975(1000) = 1.9623 (table); Cornish–Fisher (coefficients in the test above):
    // z + g1/1000 + g2/1000² = 1.959964 + 0.0023723 + 0.0000028 = 1.9623391.
    EXPECT_NEAR(k1000, 1.962339, 1e-5);
}

TEST(Uncertainty, StudentTPreconditionsThrow) {
    // 0 < p < 1, ν ≥ 1.
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(0.0, 10.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(1.0, 10.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(-0.5, 10.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(1.5, 10.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(0.95, 0.5)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(0.95, 0.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(student_t_coverage_factor(0.95, -3.0)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(
                     student_t_coverage_factor(std::numeric_limits<double>::quiet_NaN(), 10.0)),
                 std::invalid_argument);
}

}  // namespace
