// Unit tests for gyrocal/metrology/tilt_model.hpp: SPEC Appendix A.4.2, the error from a tilt ψ
// between the sensitive plane and the table plane.
//
// Closed form used throughout (derived here, independently of the code). Write e² = sin²ψ and
// f(φ) = √(1 − e²cos²φ) (the ellipse's speed over r). The sensed angle at table angle θ is
//   s(θ) = 2π · F(θ) / F(2π),   F(θ) = ∫₀^θ f(φ) dφ   (k = 360°/C′, C′ = r·F(2π)).
// First order in e²: f ≈ 1 − (e²/2)cos²φ = 1 − (e²/4)(1 + cos 2φ), so
//   F(θ) ≈ θ(1 − e²/4) − (e²/8) sin 2θ,   F(2π) ≈ 2π(1 − e²/4),
//   s(θ) − θ ≈ −(e²/8) sin 2θ / (1 − e²/4) ≈ −(sin²ψ/8)·sin 2θ   [rad].
// Its extreme over 0°–360° is sin²ψ/8 rad, reached at θ = 45°, 135°, 225°, 315°.
// For ψ = 0.1° = π/1800 rad: sin ψ ≈ ψ, so sin²ψ/8 ≈ (π/1800)²/8 rad, and in arcsec
//   (π²/3 240 000)/8 × (648 000/π) = π·648 000/25 920 000 = π/40 = 0.0785398″.
// Second order (keeping −x²/8 of √(1 − x), x = e²cos²φ): the sin 2θ amplitude becomes
// (e²/8)(1 + e²/2) plus a −(e⁴/256) sin 4θ term that vanishes at 45°; so the extreme is
// (sin²ψ/8)(1 + sin²ψ/2) with a remaining relative error O(e⁴). For ψ = 0.1°, e²/2 = 1.5e-6
// (an extra 1.2e-7″); for ψ = 1°, e² = 3.04586e-4 and the factor is 1.000152.

#include "gyrocal/metrology/tilt_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <numbers>
#include <stdexcept>

#include "gyrocal/api/units.hpp"

namespace {

using gyrocal::Angle;
using gyrocal::metrology::tilt_error_curve;
using gyrocal::metrology::TiltErrorCurve;

constexpr double kArcsecPerRad = 648000.0 / std::numbers::pi;  // 206 264.806

// Rounding noise: F is a sum of ~1440 terms near 2π; its binary error is below
// 1440 × 1.1e-16 × 2π ≈ 1e-12 rad = 2e-7″. Simpson's error on this smooth periodic integrand
// is far smaller. So 1e-6″ bounds the numerical noise of any point of the curve.
constexpr double kNoise = 1e-6;

// Index of the curve sample nearest to `deg`; fails the test if none is within 1e-9°.
std::size_t index_at(const TiltErrorCurve& curve, double deg) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < curve.table_deg.size(); ++i) {
        if (std::abs(curve.table_deg[i] - deg) < std::abs(curve.table_deg[best] - deg)) {
            best = i;
        }
    }
    EXPECT_NEAR(curve.table_deg[best], deg, 1e-9) << "no sample at " << deg << "°";
    return best;
}

double first_order_arcsec(double psi_deg, double theta_deg) {
    const double s = std::sin(psi_deg * std::numbers::pi / 180.0);
    return -(s * s / 8.0) * std::sin(2.0 * theta_deg * std::numbers::pi / 180.0) * kArcsecPerRad;
}

TEST(TiltModel, ExtremeForTenthOfADegreeIsPointZeroEight) {
    // A.4.2: "a correct implementation reproduces 0.08″ ± 0.005″".
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    EXPECT_NEAR(curve.extreme_arcsec, 0.08, 0.005);
    // Tighter, from the closed form above: π/40 = 0.0785398″ (first order, ψ² ≈ sin²ψ); the
    // second-order and sin ψ ≠ ψ corrections are ~1e-7″, the noise < 1e-6″: tolerance 2e-6″.
    EXPECT_NEAR(curve.extreme_arcsec, std::numbers::pi / 40.0, 2e-6);
    EXPECT_NEAR(curve.extreme_arcsec, 0.07854, 5e-6);
}

TEST(TiltModel, CurveFollowsMinusSinTwoTheta) {
    // A.4.2 closed form: error(θ) = −(sin²ψ/8)·sin 2θ rad. At ψ = 0.1°:
    //   45°:  −0.0785398″ (negative: near θ = 0 the ellipse is narrowest, the sensed angle lags)
    //   135°: +0.0785398″, 225°: −0.0785398″, 315°: +0.0785398″
    //   30°:  −0.0785398 × sin 60° = −0.0785398 × 0.8660254 = −0.0680175″
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    const double pi40 = std::numbers::pi / 40.0;
    EXPECT_NEAR(curve.error_arcsec[index_at(curve, 45.0)], -pi40, 2e-6);
    EXPECT_NEAR(curve.error_arcsec[index_at(curve, 135.0)], pi40, 2e-6);
    EXPECT_NEAR(curve.error_arcsec[index_at(curve, 225.0)], -pi40, 2e-6);
    EXPECT_NEAR(curve.error_arcsec[index_at(curve, 315.0)], pi40, 2e-6);
    EXPECT_NEAR(curve.error_arcsec[index_at(curve, 30.0)], -0.0680175, 2e-6);
    // Every sample: within 2e-6″ of the first-order closed form (residual terms ≤ 1.2e-7″).
    ASSERT_EQ(curve.error_arcsec.size(), curve.table_deg.size());
    for (std::size_t i = 0; i < curve.table_deg.size(); ++i) {
        EXPECT_NEAR(curve.error_arcsec[i], first_order_arcsec(0.1, curve.table_deg[i]), 2e-6)
            << "θ = " << curve.table_deg[i];
    }
}

TEST(TiltModel, ZeroTiltGivesZeroEverywhere) {
    // ψ = 0: f ≡ 1, the projection is the circle itself, s(θ) = θ.
    const auto curve = tilt_error_curve(Angle::degrees(0.0));
    EXPECT_NEAR(curve.extreme_arcsec, 0.0, kNoise);
    for (const double e : curve.error_arcsec) {
        EXPECT_NEAR(e, 0.0, kNoise);
    }
}

TEST(TiltModel, ExtremeGrowsAsTiltSquared) {
    // sin²ψ/8: doubling ψ multiplies the extreme by sin²(0.2°)/sin²(0.1°) = 4cos²(0.1°)
    // = 4 × (1 − 3.05e-6) = 3.99999 (sin 2x = 2 sin x cos x). ψ = 0.2°: 4 × π/40 = π/10
    // = 0.3141593″ (first order; second-order factor 1 + 6.1e-6 → +1.9e-6″).
    const auto small = tilt_error_curve(Angle::degrees(0.1));
    const auto large = tilt_error_curve(Angle::degrees(0.2));
    EXPECT_NEAR(large.extreme_arcsec, std::numbers::pi / 10.0, 5e-6);
    ASSERT_GT(small.extreme_arcsec, 0.0);
    EXPECT_NEAR(large.extreme_arcsec / small.extreme_arcsec, 4.0, 1e-4);
}

TEST(TiltModel, OneDegreeNeedsTheSecondOrderTerm) {
    // ψ = 1°: sin 1° = 0.017452406, sin² = 3.0458649e-4, /8 = 3.8073311e-5 rad
    // × 206 264.806 = 7.853184″ (first order). Second order × (1 + 1.5229e-4) = 7.854380″.
    // The two differ by 1.2e-3″; the remaining O(e⁴) error is ~1e-7 × 7.85 ≈ 1e-6″. A numerical
    // integration must land on the second-order figure: tolerance 2e-5″.
    const auto curve = tilt_error_curve(Angle::degrees(1.0));
    EXPECT_NEAR(curve.extreme_arcsec, 7.854380, 2e-5);
}

TEST(TiltModel, SignOfTiltDoesNotMatter) {
    // sin²(−ψ) = sin²ψ: ψ = −0.1° gives the same π/40 = 0.0785398″ extreme.
    const auto curve = tilt_error_curve(Angle::degrees(-0.1));
    EXPECT_NEAR(curve.extreme_arcsec, std::numbers::pi / 40.0, 2e-6);
}

TEST(TiltModel, PeriodIsHalfATurn) {
    // A.4.2: period 180°: error(θ + 180°) = error(θ), since cos²(φ + π) = cos²φ.
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    for (const double theta : {10.0, 30.0, 45.0, 60.0, 100.0, 135.0, 170.0}) {
        const double a = curve.error_arcsec[index_at(curve, theta)];
        const double b = curve.error_arcsec[index_at(curve, theta + 180.0)];
        EXPECT_NEAR(a, b, kNoise) << "θ = " << theta;
    }
}

TEST(TiltModel, ZeroAtQuarterTurns) {
    // sin 2θ = 0 at θ = 0°, 90°, 180°, 270°, 360°; exactly so by symmetry (F(π/2) = F(2π)/4),
    // not only to first order.
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    for (const double theta : {0.0, 90.0, 180.0, 270.0, 360.0}) {
        EXPECT_NEAR(curve.error_arcsec[index_at(curve, theta)], 0.0, kNoise) << "θ = " << theta;
    }
}

TEST(TiltModel, CurveSpansZeroToThreeSixty) {
    // Header: θ from 0 to 360 inclusive, increasing.
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    ASSERT_GE(curve.table_deg.size(), 2u);
    ASSERT_EQ(curve.table_deg.size(), curve.error_arcsec.size());
    EXPECT_NEAR(curve.table_deg.front(), 0.0, 1e-12);
    EXPECT_NEAR(curve.table_deg.back(), 360.0, 1e-9);
    for (std::size_t i = 1; i < curve.table_deg.size(); ++i) {
        EXPECT_GT(curve.table_deg[i], curve.table_deg[i - 1]);
    }
}

TEST(TiltModel, ExtremeIsTheLargestMagnitudeOfTheCurve) {
    // extreme_arcsec = max |error| over the returned samples.
    const auto curve = tilt_error_curve(Angle::degrees(0.1));
    double largest = 0.0;
    for (const double e : curve.error_arcsec) {
        largest = std::fmax(largest, std::abs(e));
    }
    EXPECT_NEAR(curve.extreme_arcsec, largest, 1e-12);
}

TEST(TiltModel, CoarseStepsAreAccepted) {
    // steps = 8 is the smallest allowed (header); the curve still spans 0°–360°. The header
    // claims no accuracy at this step count, so none is checked; the whole-turn normalisation
    // (k = 360°/C′) makes the end point exact: error(360°) = 0.
    const auto curve = tilt_error_curve(Angle::degrees(0.1), 8);
    ASSERT_FALSE(curve.table_deg.empty());
    EXPECT_NEAR(curve.table_deg.front(), 0.0, 1e-12);
    EXPECT_NEAR(curve.table_deg.back(), 360.0, 1e-9);
    EXPECT_NEAR(curve.error_arcsec.back(), 0.0, kNoise);
}

TEST(TiltModel, PreconditionsThrow) {
    // 0 ≤ |ψ| < 90°; steps ≥ 8 and even.
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(90.0))), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(-90.0))), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(120.0))), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(0.1), 7)),
                 std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(0.1), 1441)),
                 std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(0.1), 6)),
                 std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(0.1), 0)),
                 std::invalid_argument);
    EXPECT_THROW(static_cast<void>(tilt_error_curve(Angle::degrees(0.1), -8)),
                 std::invalid_argument);
}

}  // namespace
