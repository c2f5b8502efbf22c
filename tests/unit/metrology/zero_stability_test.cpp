// Unit tests for gyrocal/metrology/zero_stability.hpp: 7.3 zero stability Bs.

#include "gyrocal/metrology/zero_stability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "gyrocal/api/units.hpp"

namespace {

using gyrocal::Angle;
using gyrocal::metrology::zero_stability;
using gyrocal::metrology::ZeroReading;

// Readings are a few arcsec, stored in degrees; the Bessel std and the division by T keep
// about 1e-15 relative, i.e. 1e-18 °/h on these 1e-3 °/h figures. 1e-12 °/h is safe and
// still a millionth of the smallest difference a wrong formula would make.
constexpr double kTol = 1e-12;

// 7.3 Decision: 15 readings 5 min apart, t = 0, 300, …, 4200 s.
std::vector<ZeroReading> spec_shape(const std::vector<double>& arcsec) {
    std::vector<ZeroReading> readings;
    for (std::size_t u = 0; u < arcsec.size(); ++u) {
        readings.push_back({300.0 * static_cast<double>(u), Angle::arcseconds(arcsec[u])});
    }
    return readings;
}

TEST(ZeroStability, SpecShapeSpansSeventyMinutes) {
    // 7.3 Decision: 15 readings 5 min apart: T = (15 − 1) × 5 min = 70 min = 7/6 h = 1.1666… h.
    const auto readings = spec_shape(std::vector<double>(15, 0.0));
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.span_h, 7.0 / 6.0, 1e-15);
    EXPECT_EQ(result.readings, 15u);
}

TEST(ZeroStability, BesselOverSpan) {
    // 7.3: Bs = s(M)/T. Readings: seven at +3.5″, seven at −3.5″, one at 0″ (alternating).
    // Mean 0; Σ(M − M̄)² = 14 × 3.5² ; s² = 14 × 3.5² / (15 − 1) = 3.5², s = 3.5″ exactly.
    // (The population std would be 3.5·√(14/15) = 3.381″.)
    // Bs = 3.5″ / (7/6 h) = 3.0 ″/h = 3.0/3600 °/h = 8.3333…e-4 °/h.
    std::vector<double> m;
    for (int u = 0; u < 7; ++u) {
        m.push_back(3.5);
        m.push_back(-3.5);
    }
    m.push_back(0.0);
    const auto readings = spec_shape(m);
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.bs.deg_h(), 3.0 / 3600.0, kTol);
    // 3.3 range-based: (3.5 − (−3.5))″ / (7/6 h) = 7 × 6/7 = 6 ″/h = 6/3600 °/h.
    EXPECT_NEAR(result.range_based.deg_h(), 6.0 / 3600.0, kTol);
}

TEST(ZeroStability, LinearDriftOverTheSpecShape) {
    // 7.3: a steady drift of 0.5″ per 5 min: M_u = 0.5·u ″, u = 0 … 14. Mean 3.5″;
    // deviations 0.5·(u − 7); Σ(u − 7)² = 2·(1 + 4 + 9 + 16 + 25 + 36 + 49) = 280;
    // Σ dev² = 0.25 × 280 = 70; s² = 70/14 = 5; s = √5 = 2.2360680″.
    // Bs = √5″ / (7/6 h) = 6√5/7 = 13.416408/7 = 1.9166297 ″/h → /3600 = 5.3239714e-4 °/h.
    // Range-based: (7 − 0)″ / (7/6 h) = 6 ″/h = 1.6666667e-3 °/h.
    std::vector<double> m;
    for (int u = 0; u < 15; ++u) {
        m.push_back(0.5 * u);
    }
    const auto readings = spec_shape(m);
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.bs.deg_h(), 6.0 * std::sqrt(5.0) / 7.0 / 3600.0, kTol);
    EXPECT_NEAR(result.bs.deg_h(), 5.3239714e-4, 1e-11);
    EXPECT_NEAR(result.range_based.deg_h(), 6.0 / 3600.0, kTol);
}

TEST(ZeroStability, UnorderedReadingsUseEarliestToLatest) {
    // 7.3: T from the first to the last reading in time, not in input order, and independent
    // of the origin. Given in the order t = 1600 s, 1000 s, 1300 s with M = 2″, 0″, 1″:
    // T = 1600 − 1000 = 600 s = 1/6 h (input order would give 1300 − 1600 = −300 s).
    // s{2, 0, 1}: mean 1, squared deviations 1, 1, 0, s² = 2/2 = 1, s = 1″.
    // Bs = 1″ / (1/6 h) = 6 ″/h = 6/3600 °/h; range-based (2 − 0)″ × 6 /h = 12 ″/h.
    const std::vector<ZeroReading> readings{{1600.0, Angle::arcseconds(2.0)},
                                            {1000.0, Angle::arcseconds(0.0)},
                                            {1300.0, Angle::arcseconds(1.0)}};
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.span_h, 1.0 / 6.0, 1e-15);
    EXPECT_NEAR(result.bs.deg_h(), 6.0 / 3600.0, kTol);
    EXPECT_NEAR(result.range_based.deg_h(), 12.0 / 3600.0, kTol);
    EXPECT_EQ(result.readings, 3u);
}

TEST(ZeroStability, TwoReadings) {
    // 7.3 minimum: t = 0 and 3600 s (T = 1 h), M = 0″ and 36″ (0.01°).
    // s = |36 − 0|/√2 = 25.455844″ → Bs = 25.455844 ″/h = 0.00707107 °/h (= 0.01/√2);
    // range-based = 36 ″/h = 0.01 °/h.
    const std::vector<ZeroReading> readings{{0.0, Angle::arcseconds(0.0)},
                                            {3600.0, Angle::arcseconds(36.0)}};
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.span_h, 1.0, 1e-15);
    EXPECT_NEAR(result.bs.deg_h(), 0.01 / std::sqrt(2.0), kTol);
    EXPECT_NEAR(result.range_based.deg_h(), 0.01, kTol);
}

TEST(ZeroStability, ResultIsSignIndependent) {
    // 7.3: a drift downwards gives the same (positive) Bs: M = 0, −36″ over 1 h → 0.01/√2 °/h.
    const std::vector<ZeroReading> readings{{0.0, Angle::arcseconds(0.0)},
                                            {3600.0, Angle::arcseconds(-36.0)}};
    const auto result = zero_stability(readings);
    EXPECT_NEAR(result.bs.deg_h(), 0.01 / std::sqrt(2.0), kTol);
    EXPECT_NEAR(result.range_based.deg_h(), 0.01, kTol);
}

TEST(ZeroStability, FewerThanTwoReadingsThrows) {
    const std::vector<ZeroReading> none;
    const std::vector<ZeroReading> one{{0.0, Angle::arcseconds(1.0)}};
    EXPECT_THROW(static_cast<void>(zero_stability(none)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(zero_stability(one)), std::invalid_argument);
}

TEST(ZeroStability, ZeroSpanThrows) {
    // T = 0: all readings at the same instant; Bs = s/0 is undefined.
    const std::vector<ZeroReading> readings{{120.0, Angle::arcseconds(1.0)},
                                            {120.0, Angle::arcseconds(2.0)},
                                            {120.0, Angle::arcseconds(3.0)}};
    EXPECT_THROW(static_cast<void>(zero_stability(readings)), std::invalid_argument);
}

}  // namespace
