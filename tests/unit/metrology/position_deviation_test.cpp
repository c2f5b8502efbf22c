// Unit tests for gyrocal/metrology/position_deviation.hpp: 7.4 angular position deviation E and
// 7.5 repeatability R.

#include "gyrocal/metrology/position_deviation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "gyrocal/api/units.hpp"

namespace {

using gyrocal::Angle;
using gyrocal::metrology::angular_position_deviation;
using gyrocal::metrology::CalibrationPoint;
using gyrocal::metrology::PointRepeats;
using gyrocal::metrology::repeatability;

// Angles near 360° are stored in degrees with an ulp of 5.7e-14° = 2e-10″; a difference of two
// such readings is good to ≈ 4e-10″. 1e-8″ is safe and a millionth of the 0.01″ steps below.
constexpr double kTol = 1e-8;

// A calibration point at `nominal` degrees with standard and gyro offsets in arcsec.
CalibrationPoint point(double nominal_deg, double standard_off_arcsec, double gyro_off_arcsec) {
    const Angle nominal = Angle::degrees(nominal_deg);
    return {nominal, nominal + Angle::arcseconds(standard_off_arcsec),
            nominal + Angle::arcseconds(gyro_off_arcsec)};
}

// Deviations of one point: mean + step · pattern (arcsec).
PointRepeats repeats(double nominal_deg, double mean_arcsec, double step_arcsec,
                     const std::vector<double>& pattern) {
    PointRepeats p{Angle::degrees(nominal_deg), {}};
    for (const double d : pattern) {
        p.deviations.push_back(Angle::arcseconds(mean_arcsec + step_arcsec * d));
    }
    return p;
}

// Ten repeats with deviations 3, −3, 3, −3, 0 × 6 (in units of `step`): mean 0,
// Σd² = 4 × 9 = 36, s² = 36 / (10 − 1) = 4, s = 2 steps exactly.
// (The population std would be √3.6 = 1.897 steps.)
const std::vector<double> kTenPattern{3.0, -3.0, 3.0, -3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};

TEST(PositionDeviation, DeviationIsGyroMinusStandard) {
    // 7.4: Eᵢ = Mᵢ − Sᵢ, input order kept:
    //   30°: M = +0.25″, S = +0.05″ → E = 0.25 − 0.05 = +0.20″
    //   60°: M = −0.37″, S = −0.02″ → E = −0.37 + 0.02 = −0.35″
    //   90°: M = +0.30″, S = 0″     → E = +0.30″
    const std::vector<CalibrationPoint> pts{point(30.0, 0.05, 0.25), point(60.0, -0.02, -0.37),
                                            point(90.0, 0.0, 0.30)};
    const auto result = angular_position_deviation(pts);
    ASSERT_EQ(result.points.size(), 3u);
    EXPECT_NEAR(result.points[0].nominal.deg(), 30.0, 1e-12);
    EXPECT_NEAR(result.points[0].deviation.arcsec(), 0.20, kTol);
    EXPECT_NEAR(result.points[1].nominal.deg(), 60.0, 1e-12);
    EXPECT_NEAR(result.points[1].deviation.arcsec(), -0.35, kTol);
    EXPECT_NEAR(result.points[2].nominal.deg(), 90.0, 1e-12);
    EXPECT_NEAR(result.points[2].deviation.arcsec(), 0.30, kTol);
}

TEST(PositionDeviation, NegativeExtremeKeepsItsSign) {
    // 7.4: E = ± max |Eᵢ|. With E = +0.20, −0.35, +0.30″: |E| = 0.20, 0.35, 0.30, max 0.35″
    // at 60°, where Eᵢ is negative: e = 0.35″, signed_extreme = −0.35″. (Taking max Eᵢ would
    // give +0.30″; taking min |Eᵢ| 0.20″.)
    const std::vector<CalibrationPoint> pts{point(30.0, 0.05, 0.25), point(60.0, -0.02, -0.37),
                                            point(90.0, 0.0, 0.30)};
    const auto result = angular_position_deviation(pts);
    EXPECT_NEAR(result.e.arcsec(), 0.35, kTol);
    EXPECT_NEAR(result.signed_extreme.arcsec(), -0.35, kTol);
}

TEST(PositionDeviation, PositiveExtreme) {
    // 7.4: E = −0.10, +0.42, −0.41″ at 120°, 240°, 360° (S exactly nominal):
    // max |E| = 0.42″ (beats 0.41 by 0.01″), signed +0.42″.
    const std::vector<CalibrationPoint> pts{point(120.0, 0.0, -0.10), point(240.0, 0.0, 0.42),
                                            point(360.0, 0.0, -0.41)};
    const auto result = angular_position_deviation(pts);
    EXPECT_NEAR(result.e.arcsec(), 0.42, kTol);
    EXPECT_NEAR(result.signed_extreme.arcsec(), 0.42, kTol);
}

TEST(PositionDeviation, TwelveSpecPoints) {
    // 7.4: twelve points 30° … 360°, standard reads nominal, gyro reads nominal + 0.01·i″ for
    // i = 1 … 11 and −0.50″ at 360° (i = 12). |E| max = 0.50″ at 360°, negative.
    std::vector<CalibrationPoint> pts;
    for (int i = 1; i <= 11; ++i) {
        pts.push_back(point(30.0 * i, 0.0, 0.01 * i));
    }
    pts.push_back(point(360.0, 0.0, -0.50));
    const auto result = angular_position_deviation(pts);
    ASSERT_EQ(result.points.size(), 12u);
    // Point 7 (210°): E = 0.07″.
    EXPECT_NEAR(result.points[6].deviation.arcsec(), 0.07, kTol);
    EXPECT_NEAR(result.e.arcsec(), 0.50, kTol);
    EXPECT_NEAR(result.signed_extreme.arcsec(), -0.50, kTol);
}

TEST(PositionDeviation, EmptyInputThrows) {
    const std::vector<CalibrationPoint> none;
    EXPECT_THROW(static_cast<void>(angular_position_deviation(none)), std::invalid_argument);
}

TEST(Repeatability, BesselPerPointAndMaximum) {
    // 7.5: Rᵢ = Bessel s over 10 repeats; R = max Rᵢ. With the 3, −3, 3, −3, 0 × 6 pattern
    // (s = 2 steps) around different means (the mean must not matter):
    //   30°: mean +0.10″, step 0.030″ → R₁ = 2 × 0.030 = 0.060″
    //   60°: mean −0.20″, step 0.045″ → R₂ = 2 × 0.045 = 0.090″  (the largest: R)
    //   90°: mean +0.05″, step 0.020″ → R₃ = 2 × 0.020 = 0.040″
    const std::vector<PointRepeats> pts{repeats(30.0, 0.10, 0.030, kTenPattern),
                                        repeats(60.0, -0.20, 0.045, kTenPattern),
                                        repeats(90.0, 0.05, 0.020, kTenPattern)};
    const auto result = repeatability(pts);
    ASSERT_EQ(result.points.size(), 3u);
    EXPECT_NEAR(result.points[0].nominal.deg(), 30.0, 1e-12);
    EXPECT_NEAR(result.points[0].r.arcsec(), 0.060, kTol);
    EXPECT_EQ(result.points[0].repeats, 10u);
    EXPECT_NEAR(result.points[1].nominal.deg(), 60.0, 1e-12);
    EXPECT_NEAR(result.points[1].r.arcsec(), 0.090, kTol);
    EXPECT_NEAR(result.points[2].nominal.deg(), 90.0, 1e-12);
    EXPECT_NEAR(result.points[2].r.arcsec(), 0.040, kTol);
    EXPECT_NEAR(result.r.arcsec(), 0.090, kTol);
    EXPECT_EQ(result.min_repeats, 10u);
}

TEST(Repeatability, MinRepeatsIsTheFewest) {
    // 7.5 / Appendix A dof: points with 3 and 2 repeats.
    //   30°: 0.01 × {1, 5, 9}″: mean 0.05; dev² 0.0016, 0, 0.0016; s² = 0.0032/2 = 0.0016,
    //        s = 0.04″
    //   60°: {0, 0.2}″: s = 0.2/√2 = 0.1414214″ (the largest)
    // min_repeats = min(3, 2) = 2.
    const std::vector<PointRepeats> pts{repeats(30.0, 0.0, 0.01, {1.0, 5.0, 9.0}),
                                        repeats(60.0, 0.0, 0.2, {0.0, 1.0})};
    const auto result = repeatability(pts);
    ASSERT_EQ(result.points.size(), 2u);
    EXPECT_NEAR(result.points[0].r.arcsec(), 0.04, kTol);
    EXPECT_EQ(result.points[0].repeats, 3u);
    EXPECT_NEAR(result.points[1].r.arcsec(), 0.2 / std::sqrt(2.0), kTol);
    EXPECT_EQ(result.points[1].repeats, 2u);
    EXPECT_NEAR(result.r.arcsec(), 0.2 / std::sqrt(2.0), kTol);
    EXPECT_EQ(result.min_repeats, 2u);
}

TEST(Repeatability, IdenticalRepeatsGiveZero) {
    // 7.5: the same deviation 0.12″ three times: s = 0.
    const std::vector<PointRepeats> pts{repeats(180.0, 0.12, 0.0, {0.0, 0.0, 0.0})};
    const auto result = repeatability(pts);
    EXPECT_NEAR(result.r.arcsec(), 0.0, kTol);
}

TEST(Repeatability, FewerThanTwoRepeatsThrows) {
    // 7.5 precondition: Bessel needs at least two repeats at every point.
    const std::vector<PointRepeats> one_repeat{repeats(30.0, 0.0, 0.01, {1.0, 5.0, 9.0}),
                                               repeats(60.0, 0.0, 0.01, {1.0})};
    EXPECT_THROW(static_cast<void>(repeatability(one_repeat)), std::invalid_argument);
    const std::vector<PointRepeats> no_repeat{repeats(30.0, 0.0, 0.01, {})};
    EXPECT_THROW(static_cast<void>(repeatability(no_repeat)), std::invalid_argument);
}

TEST(Repeatability, EmptyInputThrows) {
    const std::vector<PointRepeats> none;
    EXPECT_THROW(static_cast<void>(repeatability(none)), std::invalid_argument);
}

}  // namespace
