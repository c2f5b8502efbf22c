// sim.gyro.noise (issue 27 item 5) against closed forms: the rate random walk's variance after T,
// the flicker terms' steady-state variance, the quantization's white, uniform angle error, and
// the Allan deviation of each rate noise alone (IEEE Std 952 C.1: σ(τ) = N/√τ, K·√(τ/3), 0.664·B).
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
    p.gyro.arw_deg_rt_h = n.arw_deg_sqrt_h;  // as sim_config.cpp sets it from the noise block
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
    // Twelve Gauss–Markov terms each of variance B²·ln 4/π: 12·ln 4/π·B² = 5.2952 (°/h)² at
    // B = 1, at t = 0 as at any time.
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
    const double want = 12.0 * std::log(4.0) / std::numbers::pi;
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

// The overlapping Allan variance of angles x (°) sampled every tau0_s at averaging factor m,
// (°/h)², written out from its definition (IEEE 952 C.1), independent of procedures/metrology.
double allan_variance_deg_h(const std::vector<double>& x, double tau0_s, std::size_t m) {
    double sum = 0.0;
    for (std::size_t i = 0; i + 2 * m < x.size(); ++i) {
        const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        sum += d * d;
    }
    const double tau = static_cast<double>(m) * tau0_s;
    return sum / (2.0 * tau * tau * static_cast<double>(x.size() - 2 * m)) * 3600.0 * 3600.0;
}

// The sensed angle (no counter quantization) of `seeds` records of `seconds` at 100 Hz, and the
// Allan variance at each of `ms` averaged over them.
std::vector<double> mean_allan_variance(const GyroNoise& n, int seeds, double seconds,
                                        const std::vector<std::size_t>& ms) {
    const SimParams p = noisy(n);
    std::vector<double> mean(ms.size(), 0.0);
    const auto samples = static_cast<std::size_t>(seconds * 100.0);
    for (int seed = 1; seed <= seeds; ++seed) {
        TurntableModel table(p.turntable, 1);
        GyroModel g(p.gyro, p.site, static_cast<std::uint64_t>(40 + seed));
        std::vector<double> x;
        for (std::size_t i = 0; i < samples; ++i) {
            g.advance(0.01 * static_cast<double>(i), table);
            x.push_back(g.sensed_total_deg());
        }
        for (std::size_t j = 0; j < ms.size(); ++j) {
            mean[j] += allan_variance_deg_h(x, 0.01, ms[j]) / seeds;
        }
    }
    return mean;
}

// σ̂² over `seeds` records of n samples scatters by √(2/(seeds·edf)) relative, edf ≈ c·n/m for
// m ≪ n (Howe's EDF: c = 3/2 white FM, 5/4 flicker FM, 1 random-walk FM); four of those in σ²,
// half that in σ.
double tolerance(double c, int seeds, double seconds, std::size_t m) {
    const double edf = c * seconds * 100.0 / static_cast<double>(m);
    return 2.0 * std::sqrt(2.0 / (seeds * edf));
}

TEST(GyroNoise, WhiteRateNoiseHasTheAllanDeviationNOverRootTau) {
    // N = 1 °/√h: σ(τ) = N/√(τ/3600 s) = 60/√τ °/h, τ in s: 600 at 0.01 s, 60 at 1 s.
    GyroNoise n;
    n.arw_deg_sqrt_h = 1.0;
    const std::vector<std::size_t> ms = {1, 10, 100};
    const auto var = mean_allan_variance(n, 1, 1000.0, ms);
    for (std::size_t j = 0; j < ms.size(); ++j) {
        const double tau = 0.01 * static_cast<double>(ms[j]);
        const double want = 60.0 / std::sqrt(tau);
        EXPECT_NEAR(std::sqrt(var[j]), want, tolerance(1.5, 1, 1000.0, ms[j]) * want) << tau;
    }
}

TEST(GyroNoise, RateRandomWalkHasTheAllanDeviationKRootTauOverThree) {
    // K = 100 °/h/√h: σ(τ) = K·√(τ/3) = 100·√(τ/10800) °/h, τ in s: 0.962 at 1 s, 1.92 at 4 s.
    GyroNoise n;
    n.rrw_deg_h_sqrt_h = 100.0;
    const std::vector<std::size_t> ms = {100, 400};
    const auto var = mean_allan_variance(n, 4, 500.0, ms);
    for (std::size_t j = 0; j < ms.size(); ++j) {
        const double tau = 0.01 * static_cast<double>(ms[j]);
        const double want = 100.0 * std::sqrt(tau / 10800.0);
        EXPECT_NEAR(std::sqrt(var[j]), want, tolerance(1.0, 4, 500.0, ms[j]) * want) << tau;
    }
}

TEST(GyroNoise, FlickerRateNoiseHasTheFlatFloorPoint664B) {
    // B = 1 °/h: σ(τ) = √(2 ln 2/π)·B = 0.6643 °/h wherever the Gauss–Markov terms (15.6 ms to
    // 18.6 h, one per factor 4) cover τ; their sum's floor, from each term's closed form
    // (gyro_model.cpp), is within 1 % of it from 0.5 s to 3000 s, which the tolerance adds.
    GyroNoise n;
    n.bias_instability_deg_h = 1.0;
    const std::vector<std::size_t> ms = {50, 200};
    const auto var = mean_allan_variance(n, 4, 500.0, ms);
    const double want = std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi);
    for (std::size_t j = 0; j < ms.size(); ++j) {
        EXPECT_NEAR(std::sqrt(var[j]), want, (0.01 + tolerance(1.25, 4, 500.0, ms[j])) * want)
            << 0.01 * static_cast<double>(ms[j]);
    }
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
