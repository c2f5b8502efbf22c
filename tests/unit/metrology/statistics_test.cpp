// Unit tests for gyrocal/metrology/statistics.hpp: the elementary statistics behind 7.1, 7.3
// and 7.5. Every expected figure is worked by hand in the comment above its assertion.

#include "gyrocal/metrology/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {

using gyrocal::metrology::bessel_stddev;
using gyrocal::metrology::fit_line;
using gyrocal::metrology::mean;
using gyrocal::metrology::range;

// Integers and quarters are exact in binary, so sums of a few of them carry no rounding; a
// tolerance of 1e-12 only absorbs the final division or square root.
constexpr double kTight = 1e-12;

TEST(Statistics, MeanOfSmallIntegers) {
    // 7.1 (K = mean Kᵢ): (1 + 2 + 3 + 4) / 4 = 10 / 4 = 2.5
    const std::vector<double> v{1.0, 2.0, 3.0, 4.0};
    EXPECT_NEAR(mean(v), 2.5, kTight);
}

TEST(Statistics, MeanOfOneValueIsThatValue) {
    // 7.1: a single run gives K = K₁: 7 / 1 = 7
    const std::vector<double> v{7.0};
    EXPECT_NEAR(mean(v), 7.0, kTight);
}

TEST(Statistics, MeanOfMixedSigns) {
    // (−3 + 1 + 5 − 7) / 4 = −4 / 4 = −1
    const std::vector<double> v{-3.0, 1.0, 5.0, -7.0};
    EXPECT_NEAR(mean(v), -1.0, kTight);
}

TEST(Statistics, BesselStddevUsesNMinusOne) {
    // 7.3 / 7.5 (Bessel): values 1, 5, 9; mean 5; squared deviations 16, 0, 16, sum 32;
    // s² = 32 / (3 − 1) = 16, s = 4. (The population formula would give √(32/3) ≈ 3.266.)
    const std::vector<double> v{1.0, 5.0, 9.0};
    EXPECT_NEAR(bessel_stddev(v), 4.0, kTight);
}

TEST(Statistics, BesselStddevEightValues) {
    // 7.3 (Bessel): 2, 4, 4, 4, 5, 5, 7, 9; sum 40, mean 5; squared deviations
    // 9, 1, 1, 1, 0, 0, 4, 16, sum 32; s² = 32 / 7 = 4.571428571…, s = 2.138089935…
    // (the population value would be exactly √(32/8) = 2).
    const std::vector<double> v{2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0};
    EXPECT_NEAR(bessel_stddev(v), std::sqrt(32.0 / 7.0), kTight);
    EXPECT_NEAR(bessel_stddev(v), 2.1380899, 1e-7);
}

TEST(Statistics, BesselStddevOfTwoValues) {
    // 7.5 with two repeats: 0 and 2; mean 1; squared deviations 1, 1; s² = 2 / 1, s = √2
    const std::vector<double> v{0.0, 2.0};
    EXPECT_NEAR(bessel_stddev(v), std::sqrt(2.0), kTight);
}

TEST(Statistics, BesselStddevOfConstantIsZero) {
    // 7.3: a gyro that does not drift: every deviation 0, s = 0
    const std::vector<double> v{3.25, 3.25, 3.25, 3.25};
    EXPECT_NEAR(bessel_stddev(v), 0.0, kTight);
}

TEST(Statistics, BesselStddevIsStableForLargeOffset) {
    // 7.5: readings near 360° expressed in arcsec (1 296 000″) with a small spread. Same
    // deviations as {1, 5, 9}: 1 296 001, 1 296 005, 1 296 009 → s = 4 exactly. These
    // integers and their deviations from the mean are exact in binary, so a two-pass (or
    // Welford) evaluation is exact; the naive Σx² − n·x̄² loses about 1e-3 to cancellation
    // (Σx² ≈ 5e12, ulp ≈ 1e-3), which this 1e-9 tolerance rejects.
    const std::vector<double> v{1296001.0, 1296005.0, 1296009.0};
    EXPECT_NEAR(bessel_stddev(v), 4.0, 1e-9);
}

TEST(Statistics, RangeIsMaxMinusMin) {
    // 3.3 (range-based zero drift): max 7, min −1, range 7 − (−1) = 8, whatever the order
    const std::vector<double> v{3.0, -1.0, 7.0, 2.0};
    EXPECT_NEAR(range(v), 8.0, kTight);
}

TEST(Statistics, RangeOfOneValueIsZero) {
    // 7 − 7 = 0
    const std::vector<double> v{7.0};
    EXPECT_NEAR(range(v), 0.0, kTight);
}

TEST(Statistics, FitLineThroughExactPoints) {
    // 7.1 supplementary LSQ: (0, 1), (1, 3), (2, 5) lie on y = 2x + 1; residuals all 0.
    const std::vector<double> x{0.0, 1.0, 2.0};
    const std::vector<double> y{1.0, 3.0, 5.0};
    const auto fit = fit_line(x, y);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->slope, 2.0, kTight);
    EXPECT_NEAR(fit->intercept, 1.0, kTight);
    EXPECT_NEAR(fit->residual_stddev, 0.0, kTight);
}

TEST(Statistics, FitLineResidualStddevUsesNMinusTwo) {
    // 7.1: y = 2x + 1 plus a residual pattern r = 0.5·(1, −1, −1, 1) at x = 0, 1, 2, 3.
    // r is orthogonal to (1, 1, 1, 1) (sum 0) and to x (0 − 1 − 2 + 3 = 0), so it does not
    // move the fit: slope 2, intercept 1 exactly. y = 1.5, 2.5, 4.5, 7.5.
    // Σr² = 4 · 0.25 = 1; with n − 2 = 2 dof: s = √(1/2) = 0.70710678…
    // (n − 1 would give √(1/3) ≈ 0.577, n would give 0.5.)
    const std::vector<double> x{0.0, 1.0, 2.0, 3.0};
    const std::vector<double> y{1.5, 2.5, 4.5, 7.5};
    const auto fit = fit_line(x, y);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->slope, 2.0, kTight);
    EXPECT_NEAR(fit->intercept, 1.0, kTight);
    EXPECT_NEAR(fit->residual_stddev, std::sqrt(0.5), kTight);
}

TEST(Statistics, FitLineNegativeSlopeUnorderedX) {
    // y = −3x + 10 sampled at x = 4, 0, 2 (in that order): y = −2, 10, 4. Order does not
    // matter to least squares: slope −3, intercept 10, residuals 0.
    const std::vector<double> x{4.0, 0.0, 2.0};
    const std::vector<double> y{-2.0, 10.0, 4.0};
    const auto fit = fit_line(x, y);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->slope, -3.0, kTight);
    EXPECT_NEAR(fit->intercept, 10.0, kTight);
    EXPECT_NEAR(fit->residual_stddev, 0.0, kTight);
}

TEST(Statistics, FitLineTwoPointsHasZeroResidual) {
    // (1, 2) and (3, 8): slope (8 − 2) / (3 − 1) = 3; intercept 2 − 3·1 = −1; the header
    // states residual_stddev = 0 for exactly two points (0 dof, not 0/0).
    const std::vector<double> x{1.0, 3.0};
    const std::vector<double> y{2.0, 8.0};
    const auto fit = fit_line(x, y);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->slope, 3.0, kTight);
    EXPECT_NEAR(fit->intercept, -1.0, kTight);
    EXPECT_EQ(fit->residual_stddev, 0.0);
}

TEST(Statistics, FitLineNeedsTwoPoints) {
    // 7.1 with one run: no line can be fitted.
    const std::vector<double> one_x{60.0};
    const std::vector<double> one_y{60000.0};
    EXPECT_FALSE(fit_line(one_x, one_y).has_value());
    const std::vector<double> none;
    EXPECT_FALSE(fit_line(none, none).has_value());
}

TEST(Statistics, FitLineWithEqualXIsAbsent) {
    // All x equal: Σ(x − x̄)² = 0, the slope is undefined.
    const std::vector<double> x{2.0, 2.0, 2.0};
    const std::vector<double> y{1.0, 2.0, 3.0};
    EXPECT_FALSE(fit_line(x, y).has_value());
}

TEST(Statistics, PreconditionsThrow) {
    const std::vector<double> none;
    const std::vector<double> one{1.0};
    EXPECT_THROW(static_cast<void>(mean(none)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(range(none)), std::invalid_argument);
    EXPECT_THROW(static_cast<void>(bessel_stddev(none)), std::invalid_argument);
    // Bessel needs n − 1 ≥ 1.
    EXPECT_THROW(static_cast<void>(bessel_stddev(one)), std::invalid_argument);
}

TEST(Statistics, FitLineSizeMismatchThrows) {
    const std::vector<double> x{0.0, 1.0, 2.0};
    const std::vector<double> y{0.0, 1.0};
    EXPECT_THROW(static_cast<void>(fit_line(x, y)), std::invalid_argument);
}

}  // namespace
