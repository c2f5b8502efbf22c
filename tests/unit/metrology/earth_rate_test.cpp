// Unit tests for gyrocal/metrology/earth_rate.hpp (SPEC "Physical constants"; clause 7.7).

#include "gyrocal/metrology/earth_rate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "gyrocal/api/units.hpp"

namespace {

using gyrocal::metrology::earth_rate_along;
using gyrocal::metrology::kEarthRate;
using gyrocal::metrology::kEarthRateRadPerS;
using gyrocal::metrology::parse_pointing;
using gyrocal::metrology::Pointing;
using gyrocal::metrology::to_string;

// Ωe = 7.292115e-5 rad/s. Rates are compared in rad/s; the round trip rad → ° → rad costs a
// few ulp (≈1e-20 rad/s), so 1e-15 rad/s (≈2e-11 of Ωe) is tight yet safe.
constexpr double kOmega = 7.292115e-5;
constexpr double kTol = 1e-15;

double deg2rad(double deg) {
    return deg * std::numbers::pi / 180.0;
}

TEST(EarthRate, ConstantInDegreesPerHour) {
    // Physical constants: Ωe = 7.292115e-5 rad/s × (180/π = 57.2957795) × 3600 s/h
    // = 7.292115e-5 × 206264.806 = 15.0410669 °/h (the spec's 15.041 °/h).
    EXPECT_DOUBLE_EQ(kEarthRateRadPerS, kOmega);
    EXPECT_NEAR(kEarthRate.rad_s(), kOmega, kTol);
    EXPECT_NEAR(kEarthRate.deg_h(), 15.0410669, 1e-6);
}

TEST(EarthRate, UpIsSineOfLatitude) {
    // Up: Ωe·sin φ.
    // φ = 0: sin 0 = 0 → 0.
    EXPECT_NEAR(earth_rate_along(Pointing::up, 0.0).rad_s(), 0.0, kTol);
    // φ = 30°: sin 30° = 1/2 → 3.6460575e-5 rad/s (= 15.0410669/2 = 7.5205334 °/h).
    EXPECT_NEAR(earth_rate_along(Pointing::up, 30.0).rad_s(), kOmega / 2.0, kTol);
    EXPECT_NEAR(earth_rate_along(Pointing::up, 30.0).deg_h(), 7.5205334, 1e-6);
    // φ = 90° (pole): sin 90° = 1 → the full Ωe.
    EXPECT_NEAR(earth_rate_along(Pointing::up, 90.0).rad_s(), kOmega, kTol);
    // φ = −30° (southern hemisphere): sin(−30°) = −1/2 → −Ωe/2; the vertical turns the other
    // way relative to the Earth's axis.
    EXPECT_NEAR(earth_rate_along(Pointing::up, -30.0).rad_s(), -kOmega / 2.0, kTol);
    // φ = 45°: sin 45° = √2/2 → 15.0410669 × 0.70710678 = 10.6066017 + 0.0290387
    // = 10.6356404 °/h.
    EXPECT_NEAR(earth_rate_along(Pointing::up, 45.0).deg_h(), 10.6356404, 1e-6);
}

TEST(EarthRate, UpAt40NorthMatchesTheIssue) {
    // 7.1 issue case: 15.0410669 × sin 40° (0.64278761) = 9.6418142 + 0.0263973
    // = 9.6682115 °/h.
    EXPECT_NEAR(earth_rate_along(Pointing::up, 40.0).deg_h(), 9.6682115, 1e-6);
}

TEST(EarthRate, NorthIsCosineOfLatitude) {
    // North: Ωe·cos φ.
    // φ = 0 (equator): cos 0 = 1 → Ωe.
    EXPECT_NEAR(earth_rate_along(Pointing::north, 0.0).rad_s(), kOmega, kTol);
    // φ = 60°: cos 60° = 1/2 → Ωe/2.
    EXPECT_NEAR(earth_rate_along(Pointing::north, 60.0).rad_s(), kOmega / 2.0, kTol);
    // φ = −60°: cos is even → still +Ωe/2 (the horizontal north component is always ≥ 0).
    EXPECT_NEAR(earth_rate_along(Pointing::north, -60.0).rad_s(), kOmega / 2.0, kTol);
    // φ = 90°: cos 90° = 0 (6e-17 in binary; × Ωe ≈ 4e-21 rad/s, inside kTol).
    EXPECT_NEAR(earth_rate_along(Pointing::north, 90.0).rad_s(), 0.0, kTol);
    // φ = 40°: cos 40° = 0.76604444 → 15.0410669 × 0.76604444 = 11.4906666 + 0.0314591
    // = 11.5221257 °/h.
    EXPECT_NEAR(earth_rate_along(Pointing::north, 40.0).deg_h(), 11.5221257, 1e-6);
}

TEST(EarthRate, SouthIsMinusNorth) {
    // South: −Ωe·cos φ. φ = 0: −Ωe; φ = 60°: −Ωe/2.
    EXPECT_NEAR(earth_rate_along(Pointing::south, 0.0).rad_s(), -kOmega, kTol);
    EXPECT_NEAR(earth_rate_along(Pointing::south, 60.0).rad_s(), -kOmega / 2.0, kTol);
    EXPECT_NEAR(earth_rate_along(Pointing::south, 40.0).deg_h(), -11.5221257, 1e-6);
}

TEST(EarthRate, EastAndWestSeeNothing) {
    // East/west: the Earth's axis lies in the meridian plane, perpendicular to east: 0.
    for (const double lat : {-90.0, -40.0, 0.0, 40.0, 90.0}) {
        EXPECT_NEAR(earth_rate_along(Pointing::east, lat).rad_s(), 0.0, kTol) << lat;
        EXPECT_NEAR(earth_rate_along(Pointing::west, lat).rad_s(), 0.0, kTol) << lat;
    }
}

TEST(EarthRate, UpAndNorthComponentsRebuildOmega) {
    // sin²φ + cos²φ = 1: at any latitude (here 37.5°, not a special angle), the up and north
    // components are the two legs of Ωe: up² + north² = Ωe².
    const double up = earth_rate_along(Pointing::up, 37.5).rad_s();
    const double north = earth_rate_along(Pointing::north, 37.5).rad_s();
    EXPECT_NEAR(std::hypot(up, north), kOmega, kTol);
    // and each leg separately: Ωe·sin 37.5°, Ωe·cos 37.5° (closed form, std::sin of the radian
    // value; 37.5° = 0.654498 rad).
    EXPECT_NEAR(up, kOmega * std::sin(deg2rad(37.5)), kTol);
    EXPECT_NEAR(north, kOmega * std::cos(deg2rad(37.5)), kTol);
}

TEST(EarthRate, PointingRoundTripsThroughText) {
    // 7.7: every pointing has a name that parses back to it, and the names are distinct.
    const Pointing all[] = {Pointing::up, Pointing::north, Pointing::south, Pointing::east,
                            Pointing::west};
    for (const Pointing p : all) {
        const auto name = to_string(p);
        EXPECT_FALSE(name.empty());
        const auto parsed = parse_pointing(name);
        ASSERT_TRUE(parsed.has_value()) << name;
        EXPECT_EQ(*parsed, p) << name;
        for (const Pointing q : all) {
            if (q != p) {
                EXPECT_NE(to_string(q), name);
            }
        }
    }
}

TEST(EarthRate, UnknownPointingIsAbsent) {
    EXPECT_FALSE(parse_pointing("").has_value());
    EXPECT_FALSE(parse_pointing("northeast").has_value());
    EXPECT_FALSE(parse_pointing("down").has_value());
    EXPECT_FALSE(parse_pointing("60 deg/s").has_value());
}

TEST(EarthRate, LatitudeOutOfRangeThrows) {
    // Precondition −90 ≤ φ ≤ 90.
    EXPECT_THROW(static_cast<void>(earth_rate_along(Pointing::up, 90.0001)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(earth_rate_along(Pointing::north, -90.5)),
                 std::invalid_argument);
    EXPECT_THROW(static_cast<void>(earth_rate_along(Pointing::east, 180.0)), std::invalid_argument);
    // The bounds themselves are allowed.
    EXPECT_NO_THROW(static_cast<void>(earth_rate_along(Pointing::up, 90.0)));
    EXPECT_NO_THROW(static_cast<void>(earth_rate_along(Pointing::up, -90.0)));
}

TEST(EarthRate, NanLatitudeThrows) {
    // NaN does not satisfy −90 ≤ φ ≤ 90 (every comparison with NaN is false).
    EXPECT_THROW(
        static_cast<void>(earth_rate_along(Pointing::up, std::numeric_limits<double>::quiet_NaN())),
        std::invalid_argument);
}

}  // namespace
