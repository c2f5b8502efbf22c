// Issue 27: the overlapping Allan deviation, its χ² interval and the IEEE 952 slope method,
// against closed forms, a direct O(N·m) evaluation written here, and synthetic records with known
// noise terms.

#include "gyrocal/metrology/allan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace gyrocal::metrology {
namespace {

// --- χ² quantile against the closed-form CDFs of even and of one degree of freedom ----------

// P(χ²_ν ≤ x) for even ν: 1 − e^{−x/2} Σ_{k<ν/2} (x/2)^k / k!.
double chi2_cdf_even(double x, int nu) {
    double term = 1.0, sum = 0.0;
    for (int k = 0; k < nu / 2; ++k) {
        if (k > 0) {
            term *= (x / 2.0) / k;
        }
        sum += term;
    }
    return 1.0 - std::exp(-x / 2.0) * sum;
}

TEST(ChiSquareQuantile, MatchesTheClosedFormsOfEvenAndOneDegreeOfFreedom) {
    for (double p : {0.001, 0.15865525393145705, 0.5, 0.8413447460685429, 0.999}) {
        // ν = 2: the CDF 1 − e^{−x/2} inverts to −2 ln(1 − p).
        EXPECT_NEAR(chi_square_quantile(p, 2.0), -2.0 * std::log1p(-p),
                    1e-10 * -2.0 * std::log1p(-p));
        for (int nu : {4, 10, 40, 200}) {
            const double x = chi_square_quantile(p, nu);
            EXPECT_NEAR(chi2_cdf_even(x, nu), p, 1e-11) << "nu " << nu << " p " << p;
        }
        // ν = 1: P(χ²₁ ≤ x) = erf(√(x/2)).
        EXPECT_NEAR(std::erf(std::sqrt(chi_square_quantile(p, 1.0) / 2.0)), p, 1e-12);
    }
    // Tables (Abramowitz & Stegun 26.8): χ²(0.95; 10) = 18.307038, χ²(0.05; 10) = 3.940299.
    EXPECT_NEAR(chi_square_quantile(0.95, 10.0), 18.307038, 1e-6);
    EXPECT_NEAR(chi_square_quantile(0.05, 10.0), 3.940299, 1e-6);
    EXPECT_THROW(chi_square_quantile(0.0, 3.0), std::invalid_argument);
    EXPECT_THROW(chi_square_quantile(0.5, 0.0), std::invalid_argument);
}

TEST(ChiSquareQuantile, FollowsWilsonHilfertyAtLargeDegreesOfFreedom) {
    // Wilson–Hilferty: x ≈ ν (1 − 2/(9ν) + z √(2/(9ν)))³, its error O(ν^−1.5): 1e-9 at 10⁶.
    for (double nu : {1e5, 1e6, 5e6}) {
        for (double z : {-1.0, 1.0}) {
            const double p = 0.5 * std::erfc(-z / std::numbers::sqrt2);
            const double c = 2.0 / (9.0 * nu);
            const double wh = nu * std::pow(1.0 - c + z * std::sqrt(c), 3);
            EXPECT_NEAR(chi_square_quantile(p, nu), wh, 1e-7 * wh) << nu;
        }
    }
}

TEST(AllanEdf, MatchesHowesFormulasWorkedByHand) {
    // White FM, N = 1025, m = 1: (3·1024/2 − 2·1023/1025)·4/9 = (1536 − 1.996098)·4/9 = 681.7795.
    EXPECT_NEAR(allan_edf(AllanNoise::angle_random_walk, 1025, 1), 681.7795, 1e-4);
    // Random-walk FM, N = 1025, m = 256: (1023/256)·(1024² − 3·256·1024 + 4·256²)/1022²
    // = 3.99609375·(1048576 − 786432 + 262144)/1044484 = 3.99609375·0.50195886 = 2.005875.
    EXPECT_NEAR(allan_edf(AllanNoise::rate_random_walk, 1025, 256), 2.005875, 1e-5);
    // Flicker FM, N = 1025, m = 4: 5·1025²/(16·(1025 + 12)) = 5253125/16592 = 316.6059.
    EXPECT_NEAR(allan_edf(AllanNoise::bias_instability, 1025, 4), 316.6059, 1e-4);
    // White PM, N = 1025, m = 8: 1026·1009/(2·1017) = 1035234/2034 = 508.9646.
    EXPECT_NEAR(allan_edf(AllanNoise::quantization, 1025, 8), 508.9646, 1e-4);
    // N = 3 divides by N − 3 = 0: one term, one degree of freedom.
    EXPECT_EQ(allan_edf(AllanNoise::rate_random_walk, 3, 1), 1.0);
}

// --- synthetic records -------------------------------------------------------------------

// Angles (°) sampled every tau0_s of a gyro at rest with white rate noise N (°/√h), a random
// walk of the rate K (°/h/√h) and a constant rate (°/h). Each interval's increment is the exact
// integral of the continuous process, so σ²(τ) = N²/τ + K²τ/3 holds at every τ = mτ₀ (IEEE 952
// C.1), not only for m ≫ 1: white rate gives an increment N(0, N²τ₀); a Brownian rate b gives
// b·τ₀ + K τ₀^{3/2} (z₁/2 + z₂/√12) with b's own step K√τ₀ z₁.
std::vector<double> synthetic_angles(std::size_t n, double tau0_s, double arw_deg_sqrt_h,
                                     double rrw_deg_h_sqrt_h, double rate_deg_h,
                                     std::uint64_t seed) {
    std::mt19937_64 rng{seed};
    std::normal_distribution<double> z;
    const double n_s = arw_deg_sqrt_h / 60.0;        // °/√s
    const double k_s = rrw_deg_h_sqrt_h / 216000.0;  // °/s/√s: / (3600 · 60)
    const double white = n_s * std::sqrt(tau0_s);
    const double walk = k_s * std::sqrt(tau0_s);
    std::vector<double> x(n);
    double b = rate_deg_h / 3600.0;
    double angle = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = angle;
        double step = b * tau0_s;
        if (white > 0.0) {
            step += white * z(rng);
        }
        if (walk > 0.0) {
            const double z1 = z(rng);
            const double z2 = z(rng);
            step += walk * tau0_s * (0.5 * z1 + z2 / std::sqrt(12.0));
            b += walk * z1;
        }
        angle += step;
    }
    return x;
}

StaticRecord record_from_angles(const std::vector<double>& x, double tau0_s, double k) {
    StaticRecord r;
    r.tau0_s = tau0_s;
    r.counts_per_deg = k;
    r.counts.reserve(x.size());
    for (double v : x) {
        r.counts.push_back(v * k);
    }
    return r;
}

// The definition written directly: rate samples ω_j = (x_{j+1} − x_j)/τ₀, cluster means
// ȳ_k over m of them summed one by one (O(m) each), σ² = Σ (ȳ_{k+m} − ȳ_k)² / (2 (N − 2m)).
double direct_adev_deg_h(const std::vector<double>& x, double tau0_s, std::size_t m) {
    const std::size_t n = x.size();
    std::vector<double> rate(n - 1);
    for (std::size_t j = 0; j + 1 < n; ++j) {
        rate[j] = (x[j + 1] - x[j]) / tau0_s;
    }
    std::vector<double> cluster(n - m);
    for (std::size_t k = 0; k + m < n; ++k) {
        double s = 0.0;
        for (std::size_t j = k; j < k + m; ++j) {
            s += rate[j];
        }
        cluster[k] = s / static_cast<double>(m);
    }
    double sum = 0.0;
    for (std::size_t k = 0; k + 2 * m < n; ++k) {
        const double d = cluster[k + m] - cluster[k];
        sum += d * d;
    }
    return std::sqrt(sum / (2.0 * static_cast<double>(n - 2 * m))) * 3600.0;
}

TEST(AllanAnalysis, AgreesWithADirectEvaluationAtEveryTau) {
    constexpr std::size_t kN = 20001;
    constexpr double kTau0 = 0.01;
    // Both noises and the Earth's rate at 45° latitude (10.6 °/h), which must cancel.
    const auto x = synthetic_angles(kN, kTau0, 0.05, 40.0, 10.6, 7);
    const auto a = allan_analysis(record_from_angles(x, kTau0, 2768.0));
    // m = 1, 2, …, 8192: 2·8192 = 16384 ≤ N − 1 = 20000 < 2·16384.
    ASSERT_EQ(a.points.size(), 14u);
    for (std::size_t k = 0; k < a.points.size(); ++k) {
        const auto& pt = a.points[k];
        const std::size_t m = std::size_t{1} << k;
        EXPECT_EQ(pt.m, m);
        EXPECT_DOUBLE_EQ(pt.tau_s, static_cast<double>(m) * kTau0);
        EXPECT_EQ(pt.n_terms, kN - 2 * m);
        const double direct = direct_adev_deg_h(x, kTau0, m);
        EXPECT_NEAR(pt.adev_deg_h, direct, 1e-9 * direct) << "m " << m;
        EXPECT_NEAR(overlapping_adev_deg_h(x, kTau0, m), direct, 1e-9 * direct) << "m " << m;
        // The 68 % interval brackets σ and is σ·√(edf/χ²) at its two ends.
        EXPECT_LT(pt.ci68_low_deg_h, pt.adev_deg_h);
        EXPECT_GT(pt.ci68_high_deg_h, pt.adev_deg_h);
        EXPECT_NEAR(
            pt.ci68_low_deg_h,
            pt.adev_deg_h * std::sqrt(pt.edf / chi_square_quantile(0.8413447460685429, pt.edf)),
            1e-12 * pt.adev_deg_h);
    }
}

TEST(AllanAnalysis, StopsTheOctavesWhereNMinus2mReachesOne) {
    // N = 3: m = 1 only (3 − 2 = 1 term); N = 5: m = 1, 2.
    StaticRecord r{1.0, {0.0, 1.0, 3.0}, 1.0};
    auto a = allan_analysis(r);
    ASSERT_EQ(a.points.size(), 1u);
    // One second difference: 3 − 2·1 + 0 = 1 count = 1°, τ = 1 s: σ² = 1/(2·1·1) (°/s)².
    EXPECT_NEAR(a.points[0].adev_deg_h, std::sqrt(0.5) * 3600.0, 1e-9);
    EXPECT_EQ(a.points[0].n_terms, 1u);
    r.counts = {0.0, 1.0, 3.0, 2.0, 5.0};
    a = allan_analysis(r);
    ASSERT_EQ(a.points.size(), 2u);
    // m = 2: one term, x₄ − 2x₂ + x₀ = 5 − 6 + 0 = −1, τ = 2: σ² = 1/(2·4·1).
    EXPECT_NEAR(a.points[1].adev_deg_h, std::sqrt(1.0 / 8.0) * 3600.0, 1e-9);
    EXPECT_THROW(allan_analysis(StaticRecord{1.0, {0.0, 1.0}, 1.0}), std::invalid_argument);
    EXPECT_THROW(allan_analysis(StaticRecord{0.0, {0.0, 1.0, 2.0}, 1.0}), std::invalid_argument);
    EXPECT_THROW(allan_analysis(StaticRecord{1.0, {0.0, NAN, 2.0}, 1.0}), std::invalid_argument);
}

TEST(AllanAnalysis, ACountOfConstantRateHasNoNoiseAndNoLines) {
    StaticRecord r{0.01, {}, 100.0};
    for (int i = 0; i < 1000; ++i) {
        r.counts.push_back(3.0 * i);
    }
    const auto a = allan_analysis(r);
    for (const auto& pt : a.points) {
        EXPECT_EQ(pt.adev_deg_h, 0.0);
    }
    EXPECT_FALSE(a.noise.arw_deg_sqrt_h);
    EXPECT_FALSE(a.noise.rrw_deg_h_sqrt_h);
}

// 10⁷ samples at 1 Hz (116 days); a 10⁷-sample record at 100 Hz is the same analysis with τ
// scaled. N = 0.05 °/√h and K = 0.5 °/h/√h cross at τ = √3 N/K = 0.173 h = 623 s.
constexpr std::size_t kLong = 10'000'000;
constexpr double kTruthN = 0.05;
constexpr double kTruthK = 0.5;

void expect_within_5_percent(const std::optional<NoiseCoefficient>& c, double truth,
                             const char* what) {
    ASSERT_TRUE(c) << what << " not resolved";
    EXPECT_NEAR(c->value, truth, 0.05 * truth) << what;
    // The stated uncertainty covers the error (k = 3).
    EXPECT_LE(std::abs(c->value - truth), 3.0 * c->u + 1e-3 * truth) << what << " u " << c->u;
    EXPECT_GT(c->u, 0.0);
}

TEST(AllanAnalysis, RecoversAngleRandomWalkFromWhiteRateNoise) {
    const auto a = allan_analysis(
        record_from_angles(synthetic_angles(kLong, 1.0, kTruthN, 0.0, 15.0, 11), 1.0, 2768.0));
    expect_within_5_percent(a.noise.arw_deg_sqrt_h, kTruthN, "N");
    EXPECT_FALSE(a.noise.rrw_deg_h_sqrt_h);
    EXPECT_FALSE(a.noise.quantization_arcsec);
    EXPECT_FALSE(a.noise.bias_instability_deg_h);
    EXPECT_FALSE(a.noise.rate_ramp_deg_h2);
    // White rate noise is white FM: the shorter τ are identified as angle random walk.
    EXPECT_EQ(a.points[3].noise, AllanNoise::angle_random_walk);
}

TEST(AllanAnalysis, RecoversRateRandomWalkFromARandomWalkOfTheRate) {
    const auto a = allan_analysis(
        record_from_angles(synthetic_angles(kLong, 1.0, 0.0, kTruthK, 0.0, 12), 1.0, 2768.0));
    expect_within_5_percent(a.noise.rrw_deg_h_sqrt_h, kTruthK, "K");
    EXPECT_FALSE(a.noise.arw_deg_sqrt_h);
    EXPECT_FALSE(a.noise.bias_instability_deg_h);
    EXPECT_EQ(a.points[3].noise, AllanNoise::rate_random_walk);
}

TEST(AllanAnalysis, RecoversBothFromARecordWithBoth) {
    const auto a = allan_analysis(
        record_from_angles(synthetic_angles(kLong, 1.0, kTruthN, kTruthK, 15.0, 13), 1.0, 2768.0));
    expect_within_5_percent(a.noise.arw_deg_sqrt_h, kTruthN, "N");
    expect_within_5_percent(a.noise.rrw_deg_h_sqrt_h, kTruthK, "K");
    // The minimum between the two lines is not a flicker floor: no B.
    EXPECT_FALSE(a.noise.bias_instability_deg_h);
    EXPECT_FALSE(a.noise.quantization_arcsec);
    ASSERT_TRUE(a.noise.arw_deg_sqrt_h);
    EXPECT_LT(a.noise.arw_deg_sqrt_h->tau_last_s, 623.0);
    EXPECT_GT(a.noise.rrw_deg_h_sqrt_h->tau_first_s, 623.0);
}

}  // namespace
}  // namespace gyrocal::metrology
