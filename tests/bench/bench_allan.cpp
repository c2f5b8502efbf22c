// The Allan-deviation analysis of a static record (issue 27: target 10⁷ samples in ≤ 2 s on
// this machine). Makes a record of white rate noise and a random walk of the rate (N = 0.05 °/√h,
// K = 0.5 °/h/√h, 1 Hz), times metrology::allan_analysis on it, and prints the time, the rate in
// samples/s, the ratio time / target and the coefficients it read; not a ctest test.
//
//   bench_allan [samples]   (default 10000000)

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "gyrocal/metrology/allan.hpp"

int main(int argc, char** argv) {
    using namespace gyrocal::metrology;
    const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 10'000'000;
    if (n < 3) {
        std::fprintf(stderr, "bench_allan: needs at least 3 samples\n");
        return 2;
    }
    constexpr double kTau0 = 1.0, kN = 0.05, kK = 0.5, kCountsPerDeg = 2768.0;
    // The exact integral of the continuous processes over each interval (allan_test.cpp).
    std::mt19937_64 rng{1};
    std::normal_distribution<double> z;
    StaticRecord record{kTau0, {}, kCountsPerDeg};
    record.counts.resize(n);
    const double white = kN / 60.0 * std::sqrt(kTau0);
    const double walk = kK / 216000.0 * std::sqrt(kTau0);
    double rate = 15.0 / 3600.0, angle = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        record.counts[i] = angle * kCountsPerDeg;
        const double z1 = z(rng), z2 = z(rng);
        angle += rate * kTau0 + white * z(rng) + walk * kTau0 * (0.5 * z1 + z2 / std::sqrt(12.0));
        rate += walk * z1;
    }
    const auto start = std::chrono::steady_clock::now();
    const AllanAnalysis a = allan_analysis(record);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "allan_analysis: %zu samples, %zu tau, %.3f s, %.3g samples/s, "
        "time / target (2 s for 1e7, scaled) = %.3f\n",
        n, a.points.size(), seconds, static_cast<double>(n) / seconds,
        seconds / (2.0 * static_cast<double>(n) / 1e7));
    auto show = [](const char* name, const auto& c, double truth) {
        if (c) {
            std::printf("  %-26s %.6g ± %.2g (truth %g), tau %g..%g s, %zu points\n", name,
                        c->value, c->u, truth, c->tau_first_s, c->tau_last_s, c->points);
        } else {
            std::printf("  %-26s not resolved\n", name);
        }
    };
    show("N  (deg/sqrt h)", a.noise.arw_deg_sqrt_h, kN);
    show("K  (deg/h/sqrt h)", a.noise.rrw_deg_h_sqrt_h, kK);
    show("B  (deg/h)", a.noise.bias_instability_deg_h, 0.0);
    show("Q  (arcsec)", a.noise.quantization_arcsec, 0.0);
    show("R  (deg/h^2)", a.noise.rate_ramp_deg_h2, 0.0);
    return 0;
}
