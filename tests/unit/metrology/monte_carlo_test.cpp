// Unit tests for gyrocal/metrology/monte_carlo.hpp: JCGM 101 (GUM Supplement 1) propagation of
// distributions through an additive budget, its adaptive stopping rule (7.9) and the
// validation of the GUM interval (clause 8).
//
// Every expected figure below is a closed form or, for Appendix A, a numerical convolution
// done outside this code (worked out in the comment). A Monte Carlo figure is checked against
// it with a margin drawn from the run's own numerical tolerance δ_MC: the adaptive procedure
// stops when 2s ≤ δ_MC (s the standard deviation of the average over batches), so a result is
// within δ_MC of its limit with about 95 % probability and within 2δ_MC with about 99.99 %;
// the tests use 2δ_MC. The seeds are fixed, so each test is deterministic.

#include "gyrocal/metrology/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gyrocal/metrology/appendix_a.hpp"
#include "gyrocal/metrology/uncertainty.hpp"

namespace {

using gyrocal::metrology::appendix_a_budget;
using gyrocal::metrology::AppendixAInputs;
using gyrocal::metrology::Coverage;
using gyrocal::metrology::Distribution;
using gyrocal::metrology::EvaluationType;
using gyrocal::metrology::expand;
using gyrocal::metrology::ExpandedUncertainty;
using gyrocal::metrology::IntervalKind;
using gyrocal::metrology::kInfiniteDof;
using gyrocal::metrology::kMonteCarloTrialCap;
using gyrocal::metrology::MonteCarloOptions;
using gyrocal::metrology::MonteCarloResult;
using gyrocal::metrology::numerical_tolerance;
using gyrocal::metrology::propagate_monte_carlo;
using gyrocal::metrology::UncertaintyBudget;
using gyrocal::metrology::UncertaintyComponent;
using gyrocal::metrology::validate_gum;

UncertaintyComponent component(EvaluationType type, Distribution distribution, double half_width,
                               double dof = kInfiniteDof, double sensitivity = 1.0) {
    UncertaintyComponent c;
    c.name = "x";
    c.type = type;
    c.distribution = distribution;
    c.half_width = half_width;
    c.sensitivity = sensitivity;
    c.dof = dof;
    return c;
}

UncertaintyBudget budget_of(std::vector<UncertaintyComponent> components) {
    UncertaintyBudget b;
    b.measurand = "test";
    b.unit = "arcsec";
    b.components = std::move(components);
    return b;
}

UncertaintyBudget appendix_a() {
    AppendixAInputs in;  // MPE 0.10″, ψ = 0.1°, 0.005 °/h over 30 s
    in.repeatability_arcsec = 0.09;
    in.repeats = 10;
    return appendix_a_budget(in);
}

MonteCarloOptions tightened(double scale) {
    MonteCarloOptions o;
    o.tolerance_scale = scale;
    return o;
}

// ---------------------------------------------------------------------------------------------
// 7.9.2: the numerical tolerance δ of a value.

TEST(NumericalTolerance, JcgmExamplesAndEdges) {
    // u_c = 0.1451″ → 0.15 = 15·10⁻² → δ = ½·10⁻² = 0.005″ (Appendix A).
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.1451), 0.005);
    // 0.0035 = 35·10⁻⁴ → 0.00005; 1.5 = 15·10⁻¹ → 0.05; 15 = 15·10⁰ → 0.5.
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.0035), 0.00005);
    EXPECT_DOUBLE_EQ(numerical_tolerance(1.5), 0.05);
    EXPECT_DOUBLE_EQ(numerical_tolerance(15.0), 0.5);
    // Rounding to two digits can carry: 0.0996 → 0.10 = 10·10⁻² → 0.005, whereas
    // 0.0994 → 0.099 = 99·10⁻³ → 0.0005.
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.0996), 0.005);
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.0994), 0.0005);
    // Exactly a power of ten: 0.1 = 10·10⁻² → 0.005; 1 → 0.05.
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.1), 0.005);
    EXPECT_DOUBLE_EQ(numerical_tolerance(1.0), 0.05);
    // n_dig = 1: 0.15 → 0.2 = 2·10⁻¹ → 0.05; n_dig = 3: 0.1451 → 0.145 → 0.0005.
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.15, 1), 0.05);
    EXPECT_DOUBLE_EQ(numerical_tolerance(0.1451, 3), 0.0005);
}

TEST(NumericalTolerance, RefusesNonPositiveOrNonFinite) {
    EXPECT_THROW(numerical_tolerance(0.0), std::invalid_argument);
    EXPECT_THROW(numerical_tolerance(-0.1), std::invalid_argument);
    EXPECT_THROW(numerical_tolerance(std::numeric_limits<double>::quiet_NaN()),
                 std::invalid_argument);
    EXPECT_THROW(numerical_tolerance(std::numeric_limits<double>::infinity()),
                 std::invalid_argument);
    EXPECT_THROW(numerical_tolerance(0.1, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// (a) Appendix A.

TEST(MonteCarlo, AppendixAIntervalIsWiderThanTheGums) {
    // The budget (appendix_a_test): three uniform bounds a = 0.10, 0.08, 0.15″ and u(r) = 0.09″
    // with ν = 9. GUM: u_c² = 0.0577350² + 0.0461880² + 0.0866025² + 0.09²
    //                       = 0.0033333 + 0.0021333 + 0.0075000 + 0.0081000 = 0.0210667,
    // u_c = 0.1451436″, U (k = 2) = 0.2902872″.
    // Monte Carlo: u(r) becomes 0.09″·t₉, standard deviation 0.09·√(9/7) = 0.09·1.1338934
    // = 0.1020504″, so u(y)² = 0.0033333 + 0.0021333 + 0.0075000 + 0.0104143 = 0.0233810,
    // u(y) = 0.1529083″.
    // The 97.5 % point: the three uniforms sum to a piecewise-quadratic density g on
    // [−0.33, 0.33]; F(y) = ∫ g(v)·F_t₉((y − v)/0.09) dv, with F_t₉ from the incomplete beta
    // function, solved for F(y) = 0.975 by mpmath (30 digits): y = 0.2973279″. The PDF is
    // symmetric and unimodal, so the shortest 95 % interval is the symmetric one, ±0.2973″.
    // (A normal of the same u(y) would give 1.95996·0.1529083 = 0.2997″; the uniforms' light
    // tails pull it in.)
    const auto budget = appendix_a();
    // JCGM 101 8.2: a run that validates the GUM should be markedly tighter than δ: δ/5.
    const MonteCarloResult mc = propagate_monte_carlo(budget, tightened(0.2));
    ASSERT_TRUE(mc.converged);
    // δ of u(y) = 0.1529 → 0.15 → 0.005″; ×0.2 = 0.001″.
    EXPECT_DOUBLE_EQ(mc.tolerance, 0.001);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.estimate, 0.0, margin);
    EXPECT_NEAR(mc.standard_uncertainty, 0.1529083, margin);
    EXPECT_NEAR(mc.symmetric.low, -0.2973279, margin);
    EXPECT_NEAR(mc.symmetric.high, 0.2973279, margin);
    EXPECT_NEAR(mc.shortest.half_width(), 0.2973279, margin);
    // The PDF is symmetric about 0, so P(|Δ| ≤ U) = 0.95 at the same 0.2973279″ (issue 23.3).
    EXPECT_NEAR(mc.centred_half_width, 0.2973279, margin);
    // The shortest is the minimum over r, the symmetric r among them.
    EXPECT_LE(mc.shortest.length(), mc.symmetric.length());
    // 7.9.4 a): p = 0.95 → J = ⌈100/0.05⌉ = 2000 < 10⁴ → M = 10⁴.
    EXPECT_EQ(mc.batch_size, 10'000u);
    EXPECT_EQ(mc.trials, mc.batches * mc.batch_size);
    EXPECT_GE(mc.batches, 2u);

    // 8.1: y = 0 (a budget of zero-centred errors), U = 0.2902872″, δ from u_c = 0.1451″:
    // 0.005″. d_low = |0 − 0.2902872 + 0.2973279| = 0.0070407″ = d_high > 0.005″: the GUM's
    // k = 2 interval is not validated. It is short because u(r) = R treats the 9-dof
    // repeatability as known exactly.
    const ExpandedUncertainty gum = expand(budget, Coverage::fixed(2.0));
    ASSERT_NEAR(gum.u_expanded, 0.2902872, 1e-7);
    const auto v = validate_gum(0.0, gum, mc);
    EXPECT_EQ(v.compared, IntervalKind::probabilistically_symmetric);
    EXPECT_DOUBLE_EQ(v.tolerance, 0.005);
    EXPECT_NEAR(v.d_low, 0.0070407, margin);
    EXPECT_NEAR(v.d_high, 0.0070407, margin);
    EXPECT_FALSE(v.validated);
}

// ---------------------------------------------------------------------------------------------
// (b), (c) closed forms for uniform inputs.

TEST(MonteCarlo, SingleUniform) {
    // U(−1, 1): u = 1/√3 = 0.5773503 (δ: 0.58 → 0.005, ×0.2 = 0.001); the 2.5 % and 97.5 %
    // points are −0.95 and +0.95 exactly. Every interval of length 1.9 inside [−1, 1] holds
    // 95 %: the shortest has the symmetric one's length but no fixed place.
    const auto mc = propagate_monte_carlo(
        budget_of({component(EvaluationType::B, Distribution::uniform, 1.0)}), tightened(0.2));
    ASSERT_TRUE(mc.converged);
    EXPECT_DOUBLE_EQ(mc.tolerance, 0.001);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.estimate, 0.0, margin);
    EXPECT_NEAR(mc.standard_uncertainty, 1.0 / std::numbers::sqrt3, margin);
    EXPECT_NEAR(mc.symmetric.low, -0.95, margin);
    EXPECT_NEAR(mc.symmetric.high, 0.95, margin);
    // Its length is the difference of two endpoints, each within the margin: 2·margin.
    EXPECT_NEAR(mc.shortest.length(), 1.9, 2.0 * margin);
    EXPECT_LE(mc.shortest.length(), mc.symmetric.length());
    EXPECT_GE(mc.shortest.low, -1.0);
    EXPECT_LE(mc.shortest.high, 1.0);
    // No fixed place: its endpoints wander between batches, so it is not a result (issue 23.3).
    EXPECT_FALSE(mc.shortest_converged);
    // P(|Δ| ≤ U) = U = 0.95 for U(−1, 1).
    EXPECT_NEAR(mc.centred_half_width, 0.95, margin);
}

TEST(MonteCarlo, TwoEqualUniformsMakeATriangle) {
    // U(−1, 1) + U(−1, 1) is triangular on (−2, 2): P(X > x) = (2 − x)²/8, so the 97.5 % point
    // solves (2 − x)²/8 = 0.025: x = 2 − √0.2 = 2(1 − √0.05) = 1.5527864. u = √(2/3) = 0.8164966
    // (δ: 0.82 → 0.005; ×0.5 = 0.0025).
    const auto u = component(EvaluationType::B, Distribution::uniform, 1.0);
    const auto mc = propagate_monte_carlo(budget_of({u, u}), tightened(0.5));
    ASSERT_TRUE(mc.converged);
    EXPECT_DOUBLE_EQ(mc.tolerance, 0.0025);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, 0.8164966, margin);
    EXPECT_NEAR(mc.symmetric.low, -1.5527864, margin);
    EXPECT_NEAR(mc.symmetric.high, 1.5527864, margin);
    EXPECT_NEAR(mc.shortest.half_width(), 1.5527864, margin);
    // P(|Δ| > U) = 2·(2 − U)²/8 = 0.05 at the same U = 2 − √0.2.
    EXPECT_NEAR(mc.centred_half_width, 1.5527864, margin);
}

// The other transforms, each against its closed form.

TEST(MonteCarlo, TriangularInput) {
    // Triangular on (−1, 1): P(X > x) = (1 − x)²/2 = 0.025 → x = 1 − √0.05 = 0.7763932;
    // u = 1/√6 = 0.4082483 (δ: 0.41 → 0.005; ×0.5 = 0.0025).
    const auto mc = propagate_monte_carlo(
        budget_of({component(EvaluationType::B, Distribution::triangular, 1.0)}), tightened(0.5));
    ASSERT_TRUE(mc.converged);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, 0.4082483, margin);
    EXPECT_NEAR(mc.symmetric.high, 0.7763932, margin);
    EXPECT_NEAR(mc.symmetric.low, -0.7763932, margin);
}

TEST(MonteCarlo, ArcsineInput) {
    // Arcsine on (−1, 1): F(x) = ½ + arcsin(x)/π; F = 0.975 at x = sin(0.475π) = 0.9969173;
    // u = 1/√2 = 0.7071068 (δ: 0.71 → 0.005).
    const auto mc = propagate_monte_carlo(
        budget_of({component(EvaluationType::B, Distribution::u_shaped, 1.0)}));
    ASSERT_TRUE(mc.converged);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, 0.7071068, margin);
    EXPECT_NEAR(mc.symmetric.high, 0.9969173, margin);
    EXPECT_NEAR(mc.symmetric.low, -0.9969173, margin);
    EXPECT_LE(mc.symmetric.high, 1.0);
}

TEST(MonteCarlo, TypeAIsAScaledStudentT) {
    // s = 1, ν = 9: u = √(9/7) = 1.1338934 (δ: 1.1 → 0.05; ×0.2 = 0.01); the 97.5 % point of t₉
    // is 2.2621572 (tables; mpmath from the incomplete beta function). A normal of the same u
    // would give 2.2224, and the GUM's s·N(0, 1) 1.9600: both outside the margin.
    const auto mc = propagate_monte_carlo(
        budget_of({component(EvaluationType::A, Distribution::normal, 1.0, 9.0)}), tightened(0.2));
    ASSERT_TRUE(mc.converged);
    EXPECT_DOUBLE_EQ(mc.tolerance, 0.01);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, 1.1338934, margin);
    EXPECT_NEAR(mc.symmetric.high, 2.2621572, margin);
    EXPECT_NEAR(mc.symmetric.low, -2.2621572, margin);
    EXPECT_NEAR(mc.centred_half_width, 2.2621572, margin);
}

TEST(MonteCarlo, SensitivityScalesTheOutput) {
    // c = −3 on U(−1, 1): the output is U(−3, 3), u = √3 = 1.7320508 (δ: 1.7 → 0.05).
    const auto mc = propagate_monte_carlo(
        budget_of({component(EvaluationType::B, Distribution::uniform, 1.0, kInfiniteDof, -3.0)}));
    ASSERT_TRUE(mc.converged);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, std::numbers::sqrt3, margin);
    EXPECT_NEAR(mc.symmetric.high, 2.85, margin);
}

// ---------------------------------------------------------------------------------------------
// (d) reproducibility.

TEST(MonteCarlo, SameSeedSameResultOtherSeedSameWithinTolerance) {
    const auto budget = appendix_a();
    MonteCarloOptions a;
    a.seed = 42;
    const auto r1 = propagate_monte_carlo(budget, a);
    const auto r2 = propagate_monte_carlo(budget, a);
    EXPECT_EQ(r1.seed, 42u);
    EXPECT_EQ(r1.trials, r2.trials);
    EXPECT_EQ(r1.batches, r2.batches);
    EXPECT_EQ(r1.estimate, r2.estimate);
    EXPECT_EQ(r1.standard_uncertainty, r2.standard_uncertainty);
    EXPECT_EQ(r1.symmetric.low, r2.symmetric.low);
    EXPECT_EQ(r1.symmetric.high, r2.symmetric.high);
    EXPECT_EQ(r1.shortest.low, r2.shortest.low);
    EXPECT_EQ(r1.shortest.high, r2.shortest.high);
    EXPECT_EQ(r1.centred_half_width, r2.centred_half_width);
    EXPECT_EQ(r1.tolerance, r2.tolerance);
    EXPECT_EQ(r1.converged, r2.converged);

    MonteCarloOptions b;
    b.seed = 43;
    const auto r3 = propagate_monte_carlo(budget, b);
    ASSERT_TRUE(r1.converged);
    ASSERT_TRUE(r3.converged);
    EXPECT_EQ(r3.seed, 43u);
    // Other trials: a continuous output never repeats an endpoint.
    EXPECT_NE(r1.symmetric.high, r3.symmetric.high);
    EXPECT_NE(r1.estimate, r3.estimate);
    // Each is within δ of the limit at ≈95 % (s ≤ δ/2), so their difference has a standard
    // deviation ≤ √2·δ/2 = 0.71δ; 3δ is over 4 of those.
    const double margin = 3.0 * r1.tolerance;
    EXPECT_NEAR(r1.estimate, r3.estimate, margin);
    EXPECT_NEAR(r1.standard_uncertainty, r3.standard_uncertainty, margin);
    EXPECT_NEAR(r1.symmetric.low, r3.symmetric.low, margin);
    EXPECT_NEAR(r1.symmetric.high, r3.symmetric.high, margin);
}

TEST(MonteCarlo, DefaultSeedIsStated) {
    const auto r = propagate_monte_carlo(appendix_a());
    EXPECT_EQ(r.seed, MonteCarloOptions{}.seed);
}

// ---------------------------------------------------------------------------------------------
// (e) a normal budget validates the GUM.

TEST(MonteCarlo, NormalBudgetValidatesTheGum) {
    // N(0, 0.09²) + N(0, 0.12²) is N(0, 0.15²) exactly: u = √(0.0081 + 0.0144) = 0.15. The GUM
    // with ν = ∞ (Welch–Satterthwaite) takes k = z₀.₉₇₅ = 1.959964, U = 0.2939946, and its
    // interval is the true one: d_low, d_high are only the MC's noise, well below δ = 0.005.
    const auto n1 = component(EvaluationType::B, Distribution::normal, 0.09);
    const auto n2 = component(EvaluationType::A, Distribution::normal, 0.12);  // ν = ∞
    const auto budget = budget_of({n1, n2});
    const auto mc = propagate_monte_carlo(budget, tightened(0.2));
    ASSERT_TRUE(mc.converged);
    const double margin = 2.0 * mc.tolerance;
    EXPECT_NEAR(mc.standard_uncertainty, 0.15, margin);
    EXPECT_NEAR(mc.symmetric.high, 0.2939946, margin);

    const auto gum = expand(budget, Coverage::welch());
    ASSERT_NEAR(gum.u_expanded, 0.2939946, 1e-6);
    const auto v = validate_gum(0.0, gum, mc);
    EXPECT_DOUBLE_EQ(v.tolerance, 0.005);
    EXPECT_LE(v.d_low, margin);
    EXPECT_LE(v.d_high, margin);
    EXPECT_TRUE(v.validated);

    // The same against the shortest interval (the PDF is symmetric: the two coincide).
    const auto vs = validate_gum(0.0, gum, mc, IntervalKind::shortest);
    EXPECT_EQ(vs.compared, IntervalKind::shortest);
    EXPECT_TRUE(vs.validated);

    // A GUM estimate off by 0.01 (2δ) moves both endpoints past δ.
    EXPECT_FALSE(validate_gum(0.01, gum, mc).validated);
}

// ---------------------------------------------------------------------------------------------
// The trial cap and hostile inputs.

TEST(MonteCarlo, StopsAtMaxTrialsAndSaysSo) {
    // δ×0.01 on Appendix A needs ~10⁷ trials; two batches are allowed.
    MonteCarloOptions o = tightened(0.01);
    o.max_trials = 20'000;
    const auto mc = propagate_monte_carlo(appendix_a(), o);
    EXPECT_FALSE(mc.converged);
    EXPECT_EQ(mc.batches, 2u);
    EXPECT_EQ(mc.trials, 20'000u);
    // Results still come from all the trials; validation refuses an unconverged run.
    EXPECT_NEAR(mc.standard_uncertainty, 0.1529083, 0.01);
    const auto gum = expand(appendix_a(), Coverage::fixed(2.0));
    EXPECT_FALSE(validate_gum(0.0, gum, mc).validated);
}

TEST(MonteCarlo, RefusesHostileInputs) {
    const auto ok = component(EvaluationType::B, Distribution::uniform, 1.0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();

    EXPECT_THROW(propagate_monte_carlo(budget_of({})), std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({component(EvaluationType::B, Distribution::uniform, 0.0)})),
                 std::invalid_argument);  // u_c = 0
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({ok, component(EvaluationType::B, Distribution::uniform, -1.0)})),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({ok, component(EvaluationType::B, Distribution::uniform, nan)})),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({ok, component(EvaluationType::B, Distribution::uniform, inf)})),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget_of({component(
                     EvaluationType::B, Distribution::uniform, 1.0, kInfiniteDof, nan)})),
                 std::invalid_argument);
    // Type A with ν ≤ 2: t_ν has no variance.
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({component(EvaluationType::A, Distribution::normal, 1.0, 2.0)})),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(
                     budget_of({component(EvaluationType::A, Distribution::normal, 1.0, nan)})),
                 std::invalid_argument);

    const auto budget = budget_of({ok});
    auto bad = [&](auto mutate) {
        MonteCarloOptions o;
        mutate(o);
        return o;
    };
    EXPECT_THROW(propagate_monte_carlo(budget, bad([](auto& o) { o.probability = 1.0; })),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget, bad([](auto& o) { o.probability = 0.0; })),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget, bad([&](auto& o) { o.probability = nan; })),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget, bad([](auto& o) { o.significant_digits = 0; })),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget, bad([](auto& o) { o.tolerance_scale = 0.0; })),
                 std::invalid_argument);
    EXPECT_THROW(propagate_monte_carlo(budget, bad([](auto& o) { o.max_trials = 19'999; })),
                 std::invalid_argument);
    EXPECT_THROW(
        propagate_monte_carlo(budget, bad([](auto& o) { o.max_trials = kMonteCarloTrialCap + 1; })),
        std::invalid_argument);

    const MonteCarloResult mc;
    ExpandedUncertainty gum;
    gum.uc = 0.0;
    gum.u_expanded = 0.3;
    EXPECT_THROW(validate_gum(0.0, gum, mc), std::invalid_argument);
    gum.uc = 0.15;
    gum.u_expanded = -0.3;
    EXPECT_THROW(validate_gum(0.0, gum, mc), std::invalid_argument);
    gum.u_expanded = 0.3;
    EXPECT_THROW(validate_gum(nan, gum, mc), std::invalid_argument);
}

}  // namespace
