// sim.gyro.noise (issue 27 item 5) against closed forms: the rate random walk's variance after T,
// the flicker terms' steady-state variance, and the quantization's white, uniform angle error.
// Statistics over independent seeds (or grid points), with tolerances of about four standard
// errors of the estimate.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "gyrocal/sim/gyro_model.hpp"
#include "quiet_params.hpp"

namespace gyrocal::sim {
namespace {

struct Moments {
    double mean = 0.0;
    double variance = 0.0;  // Bessel
};
Moments moments(const std::vector<double>& v) {
    Moments m;
    for (const double x : v) {
        m.mean += x;
    }
    m.mean /= static_cast<double>(v.size());
    for (const double x : v) {
        m.variance += (x - m.mean) * (x - m.mean);
    }
    m.variance /= static_cast<double>(v.size() - 1);
    return m;
}

SimParams noisy(const GyroNoise& n) {
    SimParams p = test::quiet_params();
    p.gyro.noise = n;
    p.gyro.noise.given = true;
    return p;
}

TEST(GyroNoise, TheRateRandomWalkGrowsAsKSquaredTimesT) {
    // Ω(T) = K·W(T): Var = K²·T with T in hours, K in °/h/√h; K = 1, T = 20 s: 0.005556 (°/h)².
    GyroNoise n;
    n.rrw_deg_h_sqrt_h = 1.0;
    const SimParams p = noisy(n);
    std::vector<double> b;
    constexpr int kSeeds = 1000;
    for (int seed = 1; seed <= kSeeds; ++seed) {
        TurntableModel table(p.turntable, 1);
        GyroModel g(p.gyro, p.site, static_cast<std::uint64_t>(seed));
        g.advance(20.0, table);
        b.push_back(g.bias_deg_h());
    }
    const Moments m = moments(b);
    const double want = 1.0 * 20.0 / 3600.0;
    // The variance's standard error is √(2/n)·σ² = 4.5 % for n = 1000.
    EXPECT_NEAR(m.variance, want, 0.18 * want);
    EXPECT_NEAR(m.mean, 0.0, 4.0 * std::sqrt(want / kSeeds));
}

TEST(GyroNoise, TheFlickerTermsStartInTheirSteadyState) {
    // Ten Gauss–Markov terms each of variance B²·ln 4/π: 10·ln 4/π·B² = 4.4127 (°/h)² at B = 1,
    // at t = 0 as at any time.
    GyroNoise n;
    n.bias_instability_deg_h = 1.0;
    const SimParams p = noisy(n);
    std::vector<double> at0;
    std::vector<double> at10;
    for (int seed = 1; seed <= 1000; ++seed) {
        TurntableModel table(p.turntable, 1);
        GyroModel g(p.gyro, p.site, static_cast<std::uint64_t>(seed));
        at0.push_back(g.bias_deg_h());
        g.advance(10.0, table);
        at10.push_back(g.bias_deg_h());
    }
    const double want = 10.0 * std::log(4.0) / std::numbers::pi;
    EXPECT_NEAR(moments(at0).variance, want, 0.18 * want);
    EXPECT_NEAR(moments(at10).variance, want, 0.18 * want);
}

TEST(GyroNoise, QuantizationIsAWhiteUniformErrorOfTheCounts) {
    // At rest with nothing else: counts = ⌊e⌋, e uniform over ±q/2 counts. For q = 10 the counts
    // are uniform over −5 … 4: mean −0.5, variance (q² − 1)/12 = 8.25; neighbours uncorrelated.
    GyroNoise n;
    n.quantization_counts = 10.0;
    const SimParams p = noisy(n);
    TurntableModel table(p.turntable, 1);
    GyroModel g(p.gyro, p.site, 3);
    std::vector<double> c;
    constexpr int kPoints = 100000;
    for (int k = 1; k <= kPoints; ++k) {
        g.advance(0.01 * k, table);
        c.push_back(static_cast<double>(g.reading().counts_total));
    }
    const Moments m = moments(c);
    EXPECT_NEAR(m.mean, -0.5, 4.0 * std::sqrt(8.25 / kPoints));
    EXPECT_NEAR(m.variance, 8.25, 0.03 * 8.25);
    double lag1 = 0.0;
    for (std::size_t i = 1; i < c.size(); ++i) {
        lag1 += (c[i] - m.mean) * (c[i - 1] - m.mean);
    }
    lag1 /= static_cast<double>(c.size() - 1) * m.variance;
    EXPECT_NEAR(lag1, 0.0, 4.0 / std::sqrt(static_cast<double>(kPoints)));
}

TEST(GyroNoise, WithoutItTheLegacyNoiseIsUnchanged) {
    // No noise block: the Gauss–Markov bias's draws are those of before (the flicker terms are
    // zero), so a station without sim.gyro.noise reads what it read before issue 27.
    SimParams p = test::quiet_params();
    p.gyro.bias_instability_deg_h = 0.003;
    TurntableModel table(p.turntable, 1);
    GyroModel g(p.gyro, p.site, 5);
    // b₀ = σ·n(bias, 0): the first draw of the bias stream, as the constructor always made it.
    const CounterRng rng(5);
    EXPECT_DOUBLE_EQ(g.bias_deg_h(), 0.003 * rng.normal(Stream::bias, 0));
}

}  // namespace
}  // namespace gyrocal::sim
