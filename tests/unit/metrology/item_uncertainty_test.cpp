// Unit tests for the uncertainties issue 23 adds: Kl, Bs and R from their own data
// (item_uncertainty.hpp), the zero-drift term of u(Cv) (consistency.hpp) and the conformity
// of all points of E together (conformity.hpp). Every expected figure is worked out in the
// test from the model's closed form, written out here rather than called.

#include "gyrocal/metrology/item_uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "gyrocal/metrology/conformity.hpp"
#include "gyrocal/metrology/consistency.hpp"

namespace {

using namespace gyrocal;
using namespace gyrocal::metrology;

// The two-sided 95 % Student factors the tests need (tables): t95(∞) = 1.959964,
// t95(9) = 2.262157, t95(14) = 2.144787.
constexpr double kT95Inf = 1.959964;
constexpr double kT95Nine = 2.262157;

TEST(LinearityUncertainty, PropagatesEachKiThroughTheFormula) {
    // Three runs, no positioning term (MPE 0): K = (2768.0 + 2768.3 + 2768.15)/3 = 2768.15,
    // Kl = 100·0.3/2768.15 = 0.01083756 %. ∂Kl/∂Kⱼ = 100·([max] − [min])/K − Kl/(3K):
    //   c_min (run 1) = (−100 − Kl/3)/K, c_max (run 2) = (100 − Kl/3)/K, c_3 = −Kl/(3K).
    const std::vector<double> k_i{2768.0, 2768.3, 2768.15};
    const std::vector<double> u_k_i{0.0068, 0.0034, 0.0023};
    const std::vector<double> theta{60.0, 120.0, 180.0};
    const double k = 2768.15;
    const double kl = 100.0 * 0.3 / k;
    const double c1 = (-100.0 - kl / 3.0) / k;
    const double c2 = (100.0 - kl / 3.0) / k;
    const double c3 = -kl / (3.0 * k);
    const double u =
        std::sqrt(std::pow(c1 * 0.0068, 2) + std::pow(c2 * 0.0034, 2) + std::pow(c3 * 0.0023, 2));
    // ≈ √((0.0068² + 0.0034²))·100/K = 2.7465e-4 %.
    const auto r = linearity_uncertainty(k_i, u_k_i, theta, 0.0, Coverage::fixed(2.0));
    EXPECT_NEAR(r.u, u, 1e-12);
    EXPECT_NEAR(r.u, 2.7465e-4, 1e-7);
    EXPECT_DOUBLE_EQ(r.k, 2.0);
    EXPECT_NEAR(r.expanded, 2.0 * u, 1e-12);
    EXPECT_TRUE(std::isinf(r.nu_eff));
    EXPECT_NE(r.model.find("Kl"), std::string::npos);
    // Welch: every input Type B, ν_eff = ∞, k = z₀.₉₇₅.
    const auto w = linearity_uncertainty(k_i, u_k_i, theta, 0.0, Coverage::welch());
    EXPECT_NEAR(w.k, kT95Inf, 1e-5);
}

TEST(LinearityUncertainty, AddsTheTablesPositioningAtEachStop) {
    // No count term; MPE 0.10″: u(θ) = 0.1/3600/√3 = 1.6037507e-5°, u(Kⱼ) = Kⱼ·u(θ)/θⱼ.
    // Two runs, K₁ = 2768 at 60°, K₂ = 2768.2 at 360°: K = 2768.1, Kl = 100·0.2/K.
    const std::vector<double> k_i{2768.0, 2768.2};
    const std::vector<double> zero{0.0, 0.0};
    const std::vector<double> theta{60.0, 360.0};
    const double k = 2768.1;
    const double kl = 100.0 * 0.2 / k;
    const double u_theta = 0.1 / 3600.0 / std::sqrt(3.0);
    const double u1 = 2768.0 * u_theta / 60.0;
    const double u2 = 2768.2 * u_theta / 360.0;
    const double c1 = (-100.0 - kl / 2.0) / k;
    const double c2 = (100.0 - kl / 2.0) / k;
    const auto r = linearity_uncertainty(k_i, zero, theta, 0.10, Coverage::fixed(2.0));
    EXPECT_NEAR(r.u, std::hypot(c1 * u1, c2 * u2), 1e-14);
    // ≈ 100·u(θ)·√(1/60² + 1/360²) = 2.7097e-5 %.
    EXPECT_NEAR(r.u, 2.7097e-5, 1e-8);
}

TEST(LinearityUncertainty, RefusesTooFewRunsAndZeroAngles) {
    const std::vector<double> one{2768.0};
    EXPECT_THROW(linearity_uncertainty(one, one, one, 0.1, {}), std::invalid_argument);
    const std::vector<double> k_i{2768.0, 2768.2};
    const std::vector<double> theta{0.0, 60.0};
    EXPECT_THROW(linearity_uncertainty(k_i, k_i, theta, 0.1, {}), std::invalid_argument);
}

TEST(ZeroStabilityUncertainty, BesselTermAndResolutionOverT) {
    // Bs = 0.002 °/h from n = 15 readings over T = 70 min = 7/6 h; resolution one count of
    // K = 2768.1234 counts/°, δ = 1/2768.1234°.
    //   u(s)/T = 0.002/√(2·14) = 3.7796447e-4 °/h          (ν = 14)
    //   u(res)/T = δ/√12/T = 3.6126e-4/3.4641016/(7/6) = 8.93869e-5 °/h   (ν = ∞)
    //   u = √(sum of squares) = 3.88390e-4 °/h
    // Welch: ν_eff = u⁴/(u₁⁴/14) = 14·(u/u₁)⁴ = 15.6 → t95(15) = 2.131450.
    const double u1 = 0.002 / std::sqrt(28.0);
    const double u2 = (1.0 / 2768.1234) / std::sqrt(12.0) / (7.0 / 6.0);
    const double u = std::hypot(u1, u2);
    const auto r =
        zero_stability_uncertainty(0.002, 7.0 / 6.0, 15, 1.0 / 2768.1234, Coverage::fixed(2.0));
    EXPECT_NEAR(r.u, u, 1e-15);
    EXPECT_NEAR(r.u, 3.88390e-4, 1e-9);
    EXPECT_NEAR(r.expanded, 2.0 * u, 1e-15);
    const double nu = 14.0 * std::pow(u / u1, 4);
    EXPECT_NEAR(nu, 15.6, 0.05);
    const auto w =
        zero_stability_uncertainty(0.002, 7.0 / 6.0, 15, 1.0 / 2768.1234, Coverage::welch());
    EXPECT_NEAR(w.nu_eff, nu, 1e-9);
    EXPECT_NEAR(w.k, 2.131450, 1e-5);
    // Without a resolution the Bessel term alone, ν = 14: t95(14).
    const auto b = zero_stability_uncertainty(0.002, 7.0 / 6.0, 15, 0.0, Coverage::welch());
    EXPECT_NEAR(b.u, u1, 1e-15);
    EXPECT_NEAR(b.nu_eff, 14.0, 1e-9);
    EXPECT_NEAR(b.k, 2.144787, 1e-5);
    EXPECT_THROW(zero_stability_uncertainty(0.002, 0.0, 15, 0.0, {}), std::invalid_argument);
    EXPECT_THROW(zero_stability_uncertainty(0.002, 1.0, 1, 0.0, {}), std::invalid_argument);
}

TEST(RepeatabilityUncertainty, FromTheWorstPointsDegreesOfFreedom) {
    // R = 0.09″ from 10 repeats: u = 0.09/√18 = 0.0212132″, ν = 9; Welch k = t95(9).
    const auto r = repeatability_uncertainty(0.09, 10, Coverage::fixed(2.0));
    EXPECT_NEAR(r.u, 0.09 / std::sqrt(18.0), 1e-15);
    EXPECT_NEAR(r.u, 0.0212132, 1e-7);
    EXPECT_NEAR(r.expanded, 0.0424264, 1e-7);
    const auto w = repeatability_uncertainty(0.09, 10, Coverage::welch());
    EXPECT_NEAR(w.nu_eff, 9.0, 1e-12);
    EXPECT_NEAR(w.k, kT95Nine, 1e-5);
    EXPECT_NEAR(w.expanded, kT95Nine * 0.0212132, 1e-6);
    EXPECT_THROW(repeatability_uncertainty(0.09, 1, {}), std::invalid_argument);
}

TEST(ConsistencyDrift, OverEachReadingsOwnRun) {
    // D = 0.005 °/h = 18″/h = 0.005″/s. A 360° run at 1 °/s is read at t_c = 362 s, the 60 °/s
    // reference at t_ref = 8 s: u_z = 0.005·√(362² + 8²)/√3 = 0.005·362.08839/1.7320508
    // = 1.0452591″.
    const Angle z = consistency_drift_term(AngularRate::deg_per_h(0.005), 362.0, 8.0);
    EXPECT_NEAR(z.arcsec(), 1.0452591, 1e-6);
    EXPECT_THROW(consistency_drift_term(AngularRate::deg_per_h(0.005), -1.0, 8.0),
                 std::invalid_argument);
}

TEST(ConsistencyDrift, EntersUCvAtTheSlowRates) {
    // Issue 23.4's case: ψ = 0.01°, 40° N, R = 0.09″, the 1 °/s run at 362 s against 8 s.
    // Earth term: Ωe·cos 40°·sin 0.01°·|362 − 8|/√3, Ωe = 15.041067″/s:
    //   15.041067·0.76604444·1.7453284e-4·354/1.7320508 = 0.4110″.
    // Without drift: √(2·0.09² + 0.4110²) = 0.4303″; with it √(0.4303² + 1.0452591²) = 1.1304″,
    // 2.63 times larger. Over M_ref = 360°: u = 1.1304/1296000·100 % = 8.722e-5 %.
    const double earth = 15.041067 * std::cos(40.0 * std::numbers::pi / 180.0) *
                         std::sin(0.01 * std::numbers::pi / 180.0) * 354.0 / std::sqrt(3.0);
    EXPECT_NEAR(earth, 0.4110, 1e-4);
    const Angle z = consistency_drift_term(AngularRate::deg_per_h(0.005), 362.0, 8.0);
    const Angle m_ref = Angle::degrees(360.0);
    const double without =
        consistency_uncertainty_percent(Angle::arcseconds(0.09), Angle::arcseconds(earth), m_ref);
    const double with = consistency_uncertainty_percent(Angle::arcseconds(0.09),
                                                        Angle::arcseconds(earth), m_ref, z);
    const double expected_without = std::sqrt(2.0 * 0.0081 + earth * earth) / 1296000.0 * 100.0;
    const double expected_with =
        std::sqrt(2.0 * 0.0081 + earth * earth + z.arcsec() * z.arcsec()) / 1296000.0 * 100.0;
    EXPECT_NEAR(without, expected_without, 1e-15);
    EXPECT_NEAR(with, expected_with, 1e-15);
    EXPECT_NEAR(with, 8.722e-5, 2e-8);
    EXPECT_NEAR(with / without, 2.63, 0.01);
}

TEST(JointConformance, ProductOverThePoints) {
    // E₁ = 0.5″, E₂ = −0.8″, u = 0.3″, MPE 1″: p_c,i = Φ((1 − Eᵢ)/u) − Φ((−1 − Eᵢ)/u),
    // Φ(x) = ½·erfc(−x/√2): p₁ = Φ(1.6667) − Φ(−5) = 0.9522094, p₂ = Φ(6) − Φ(−0.6667)
    // = 0.7475075; together 0.7117836, below the extreme point's own 0.7475.
    const auto phi = [](double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); };
    const double p1 = phi(0.5 / 0.3) - phi(-1.5 / 0.3);
    const double p2 = phi(1.8 / 0.3) - phi(-0.2 / 0.3);
    const std::vector<double> e{0.5, -0.8};
    const double p = joint_probability_of_conformance(e, 0.3, ToleranceLimits::symmetric_mpe(1.0));
    EXPECT_NEAR(p, p1 * p2, 1e-15);
    EXPECT_NEAR(p, 0.7117836, 1e-6);
    EXPECT_THROW(joint_probability_of_conformance({}, 0.3, ToleranceLimits::symmetric_mpe(1.0)),
                 std::invalid_argument);
}

}  // namespace
