// The gyro physics against closed forms. Each test switches on one effect (quiet_params()
// turns every error off) and derives what the gyro must sense.

#include "gyrocal/sim/gyro_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "quiet_params.hpp"

namespace gyrocal::sim {
namespace {

constexpr double kEarthDegH = 7.292115e-5 * 180.0 / std::numbers::pi * 3600.0;  // 15.04107

struct Rig {
    explicit Rig(const SimParams& p) : table(p.turntable, 1), gyro(p.gyro, p.site, 2) {}
    void run_to(double t) { gyro.advance(t, table); }
    TurntableModel table;
    GyroModel gyro;
};

double deg(double rad) {
    return rad * 180.0 / std::numbers::pi;
}
double rad(double d) {
    return d * std::numbers::pi / 180.0;
}

TEST(GyroModel, EarthRateOverAnHourWithTheAxisUp) {
    // At latitude φ an upright axis sees Ωe·sin φ: over 1 h, 15.04107·sin φ degrees.
    for (double phi : {0.0, 30.0, 40.0, 60.0, -35.0}) {
        SimParams p = test::quiet_params();
        p.site.earth_rotation = true;
        p.site.latitude_deg = phi;
        Rig rig(p);
        rig.run_to(3600.0);
        EXPECT_NEAR(rig.gyro.sensed_total_deg(), kEarthDegH * std::sin(rad(phi)), 1e-9) << phi;
    }
}

TEST(GyroModel, EarthRateForEachPointing) {
    // At 40°: north sees Ωe·cos φ = 11.5222 °/h, south its negative, east and west nothing.
    SimParams p = test::quiet_params();
    p.site.earth_rotation = true;
    p.site.latitude_deg = 40.0;
    const GyroModel g(p.gyro, p.site, 1);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::up, 0.0), kEarthDegH * std::sin(rad(40)),
                1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::north, 0.0), kEarthDegH * std::cos(rad(40)),
                1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::south, 0.0), -kEarthDegH * std::cos(rad(40)),
                1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::east, 0.0), 0.0, 1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::west, 0.0), 0.0, 1e-12);
}

TEST(GyroModel, TiltCouplesTheHorizontalEarthRateAsASinusoidOfTableAngle) {
    // SPEC constants: with tilt ψ the axis also sees the perpendicular component times sin ψ.
    // Upright at 40°: horizontal (north) component Ωe·cos φ = 11.5222 °/h; the sensitive axis
    // leans ψ towards table angle θ (azimuth 0 = east), so it sees Ωe·cos φ·ψ·sin θ; at
    // θ = 90° (leaning north) that is +11.5222·0.0017453 = +0.020110 °/h on top of
    // Ωe·sin φ·(1 − ψ²/2).
    SimParams p = test::quiet_params();
    p.site.earth_rotation = true;
    p.site.latitude_deg = 40.0;
    p.gyro.tilt_deg = 0.1;
    const GyroModel g(p.gyro, p.site, 1);
    const double psi = rad(0.1);
    const double up = kEarthDegH * std::sin(rad(40)) * (1 - psi * psi / 2);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::up, 90.0),
                up + kEarthDegH * std::cos(rad(40)) * psi, 1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::up, 270.0),
                up - kEarthDegH * std::cos(rad(40)) * psi, 1e-12);
    EXPECT_NEAR(g.earth_rate_sensed_deg_h(Pointing::up, 0.0), up, 1e-12);
}

TEST(GyroModel, TiltErrorOfAppendixA42) {
    // At rest at 45°, the first-order A.4.2 error −(sin²ψ/8)·sin 2θ with ψ = 0.1° is
    // −sin²(0.1°)/8 rad = −3.8077e-7 rad = −0.078539″.
    SimParams p = test::quiet_params();
    p.gyro.tilt_deg = 0.1;
    Rig rig(p);
    ASSERT_TRUE(rig.table.move_to(0.0, 45.0, 60.0).ok());
    rig.run_to(5.0);
    const double s2 = std::sin(rad(0.1)) * std::sin(rad(0.1));
    EXPECT_NEAR((rig.gyro.sensed_total_deg() - 45.0) * 3600.0, -deg(s2 / 8.0) * 3600.0, 1e-9);
    EXPECT_NEAR((rig.gyro.sensed_total_deg() - 45.0) * 3600.0, -0.078539, 1e-6);
}

TEST(GyroModel, PeriodicNonLinearity) {
    // a·(1 − cos θ)/2: at 180° the full a = 0.5″, at 90° half, at 360° none.
    SimParams p = test::quiet_params();
    p.gyro.nonlinearity_arcsec = 0.5;
    Rig rig(p);
    ASSERT_TRUE(rig.table.move_to(0.0, 90.0, 60.0).ok());
    rig.run_to(4.0);
    EXPECT_NEAR((rig.gyro.sensed_total_deg() - 90.0) * 3600.0, 0.25, 1e-9);
    ASSERT_TRUE(rig.table.move_to(4.0, 180.0, 60.0).ok());
    rig.run_to(8.0);
    EXPECT_NEAR((rig.gyro.sensed_total_deg() - 180.0) * 3600.0, 0.5, 1e-9);
    ASSERT_TRUE(rig.table.move_to(8.0, 360.0, 60.0).ok());
    rig.run_to(14.0);
    EXPECT_NEAR((rig.gyro.sensed_total_deg() - 360.0) * 3600.0, 0.0, 1e-9);
}

TEST(GyroModel, RateDependentIntegrationError) {
    // ε(ω) = c·|ω|/100 with c = 0.3 ppm: the error is c/100·∫ω² dt. For 0→360° at 60 °/s,
    // a = 120 °/s²: cruise 5.5 s·60² = 19800, each 0.5 s ramp ∫(120t)² dt = 14400·0.5³/3 = 600,
    // total 21000 (°/s)²·s; ×0.3e-6/100 = 6.3e-5°.
    SimParams p = test::quiet_params();
    p.turntable.accel_deg_s2 = 120.0;
    p.gyro.rate_error_ppm_per_100dps = 0.3;
    Rig rig(p);
    ASSERT_TRUE(rig.table.move_to(0.0, 360.0, 60.0).ok());
    rig.run_to(10.0);
    EXPECT_NEAR(rig.gyro.sensed_total_deg() - 360.0, 6.3e-5, 1e-10);
}

TEST(GyroModel, CountsAreWholeAndWithinOneCountOfTheSensedAngle) {
    SimParams p = test::quiet_params();
    p.gyro.scale_factor_error_ppm = 0.4;
    p.site.latitude_deg = 40.0;
    Rig rig(p);
    // K_true = 2768·(1 + 0.4e-6) = 2768.0011072.
    EXPECT_NEAR(rig.gyro.k_true(), 2768.0011072, 1e-9);
    ASSERT_TRUE(rig.table.move_to(0.0, 360.0, 60.0).ok());
    for (double t = 0.05; t < 8.0; t += 0.137) {
        rig.run_to(t);
        const GyroReading r = rig.gyro.reading();
        const double exact = rig.gyro.k_true() * rig.gyro.sensed_total_deg();
        EXPECT_LE(static_cast<double>(r.counts_total), exact);
        EXPECT_GT(static_cast<double>(r.counts_total), exact - 1.0);
    }
}

TEST(GyroModel, CounterWrapsAt2To32) {
    // Start 1000 counts below 2³²; a 1° turn adds ⌊2768⌋ = 2768 counts, so the register reads
    // 2768 − 1000 = 1768 after wrapping, while the total is unwrapped.
    SimParams p = test::quiet_params();
    p.gyro.counter_start = 4294967296U - 1000U;
    Rig rig(p);
    ASSERT_TRUE(rig.table.move_to(0.0, 1.0, 10.0).ok());
    rig.run_to(2.0);
    const GyroReading r = rig.gyro.reading();
    EXPECT_EQ(r.counts_total, 2768);
    EXPECT_EQ(r.counter, 1768U);
}

TEST(GyroModel, SixteenBitCounterWrapsAt65536) {
    // 30° = 83040 counts; 83040 mod 65536 = 17504.
    SimParams p = test::quiet_params();
    p.gyro.counter_bits = 16;
    Rig rig(p);
    ASSERT_TRUE(rig.table.move_to(0.0, 30.0, 60.0).ok());
    rig.run_to(2.0);
    EXPECT_EQ(rig.gyro.reading().counts_total, 83040);
    EXPECT_EQ(rig.gyro.reading().counter, 17504U);
}

TEST(GyroModel, CounterCanBeSetNearItsWrap) {
    SimParams p = test::quiet_params();
    Rig rig(p);
    rig.gyro.set_counter_near_wrap(10);
    EXPECT_EQ(rig.gyro.reading().counter, 4294967296U - 10U);
}

TEST(GyroModel, GaussMarkovBiasHasItsSteadyStateSpread) {
    // First-order Gauss–Markov with σ = 0.01 °/h and τ = 1 s, sampled every 10 s (correlation
    // e⁻¹⁰ ≈ 5e-5: independent draws). 2000 samples estimate σ within 1/√(2·2000) = 1.6 %;
    // 6 % is almost four standard errors.
    SimParams p = test::quiet_params();
    p.gyro.bias_instability_deg_h = 0.01;
    p.gyro.bias_correlation_s = 1.0;
    Rig rig(p);
    double sum = 0.0;
    double sum_sq = 0.0;
    const int n = 2000;
    for (int i = 1; i <= n; ++i) {
        rig.run_to(10.0 * i);
        const double b = rig.gyro.bias_deg_h();
        sum += b;
        sum_sq += b * b;
    }
    const double mean = sum / n;
    const double sd = std::sqrt((sum_sq - n * mean * mean) / (n - 1));
    EXPECT_NEAR(sd, 0.01, 0.0006);
    EXPECT_NEAR(mean, 0.0, 4 * 0.01 / std::sqrt(n));
}

TEST(GyroModel, AngleRandomWalkGrowsWithTheSquareRootOfTime) {
    // ARW N = 0.01 °/√h: after 100 s = 1/36 h the angle's spread is 0.01·√(1/36) = 0.0016667°.
    // Over 400 gyros (seeds) the sample spread is within 1/√800 = 3.5 % of it; allow 12 %.
    SimParams p = test::quiet_params();
    p.gyro.arw_deg_rt_h = 0.01;
    double sum_sq = 0.0;
    const int n = 400;
    for (int i = 0; i < n; ++i) {
        TurntableModel table(p.turntable, 1);
        GyroModel g(p.gyro, p.site, static_cast<std::uint64_t>(1000 + i));
        g.advance(100.0, table);
        sum_sq += g.sensed_total_deg() * g.sensed_total_deg();
    }
    EXPECT_NEAR(std::sqrt(sum_sq / n), 0.01 / 6.0, 0.12 * 0.01 / 6.0);
}

TEST(GyroModel, ConstantBiasIntegrates) {
    // 0.002 °/h for 70 min = 0.002·70/60 = 0.0023333°.
    SimParams p = test::quiet_params();
    p.gyro.bias_deg_h = 0.002;
    Rig rig(p);
    rig.run_to(4200.0);
    EXPECT_NEAR(rig.gyro.sensed_total_deg(), 0.002 * 70.0 / 60.0, 1e-12);
}

TEST(GyroModel, AngleOutputIsCountsOverTheConfiguredScaleFactorSinceZero) {
    // 0.4 ppm scale error: after zeroing and turning 360°, the instrument reads
    // ⌊K_true·64·360⌋/(64·2768) with K_true·360 = 996480.3986 counts → 996480.3906 (to 1/64)
    // / 2768 = 360.000141° (0.51″ high: 0.4 ppm of 360° is 0.518″).
    SimParams p = test::quiet_params();
    p.gyro.scale_factor_error_ppm = 0.4;
    Rig rig(p);
    rig.gyro.zero();
    ASSERT_TRUE(rig.table.move_to(0.0, 360.0, 60.0).ok());
    rig.run_to(8.0);
    const GyroReading r = rig.gyro.reading();
    const double fine = std::floor(2768.0 * (1 + 0.4e-6) * 64.0 * 360.0);
    EXPECT_DOUBLE_EQ(r.angle_deg, fine / (64.0 * 2768.0));
    EXPECT_NEAR((r.angle_deg - 360.0) * 3600.0, 0.518, 0.03);
    EXPECT_NEAR(r.sensed_deg, 360.0, 1e-12);
}

TEST(GyroModel, CompensationForTheWrongPointingLeavesAResidualRate) {
    // Compensating for "up" at 40° (9.6683 °/h) while the axis points north (11.5222 °/h)
    // leaves 1.8539 °/h: over 60 s, 1.8539/60 = 0.030899°.
    SimParams p = test::quiet_params();
    p.site.earth_rotation = true;
    p.site.latitude_deg = 40.0;
    p.turntable.initial_pointing = Pointing::north;
    p.gyro.compensation = {EarthCompensation::Mode::fixed, Pointing::up, 40.0};
    p.gyro.interpolation = 1 << 20;  // resolve the residual, not the counts
    Rig rig(p);
    rig.gyro.zero();
    rig.run_to(60.0);
    const double residual = kEarthDegH * (std::cos(rad(40)) - std::sin(rad(40)));
    EXPECT_NEAR(rig.gyro.reading().angle_deg, residual / 60.0, 1e-6);
    // Tracking compensation removes it.
    p.gyro.compensation.mode = EarthCompensation::Mode::tracking;
    Rig tracking(p);
    tracking.gyro.zero();
    tracking.run_to(60.0);
    EXPECT_NEAR(tracking.gyro.reading().angle_deg, 0.0, 1e-6);
}

}  // namespace
}  // namespace gyrocal::sim
