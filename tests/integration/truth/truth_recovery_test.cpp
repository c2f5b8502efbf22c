// Truth recovery (issue 5): the simulator injects known errors, the station runs the clause 7
// procedure on it with `gyrocal run` (in-process, virtual time), and results.json must match
// what the injected errors imply. Every expected value is derived here from the injected
// parameters (truth.hpp's Truth) and the procedure's timing; none comes from a run.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "truth.hpp"

namespace gyrocal::truth {
namespace {

const std::vector<double> kKStops{60, 120, 180, 240, 300, 360};                              // 7.1
const std::vector<double> kEStops{30, 60, 90, 120, 150, 180, 210, 240, 270, 300, 330, 360};  // 7.4
const std::vector<double> kRates{1, 10, 60, 100, 150, 200, 250, 300};                        // 7.6

// ---- 7.1 K and 7.2 Kl ---------------------------------------------------------------------

// The count of run i is Cᵢ = ⌊K·θs(t)⌋ − ⌊K·θs(0)⌋ (counter minus its value at the zero),
// averaged over the 10 triggers and rounded to a whole count: each trigger's difference of
// floors is within 1 count of K·Δθs, so is their mean, and the rounding adds ½: 1.5 counts.
// Δθs = θᵢ + (δ₁ − δ₀) + Ω·tᵢ + b·tᵢ + ∫b_GM dt + ARW: the analysis removes Ω·tᵢ exactly (it
// turns θᵢ into θᵢ + Ω·tᵢ with the same tᵢ), the table's stop and its zero each land within
// ±p (|δ₁ − δ₀| ≤ 2p), and the noise is bounded at 5σ (Gauss–Markov σ_b, ARW N·√t).
// Returns the bound on |Kᵢ/K_true − 1 − (systematic)| for run i.
double k_run_bound(const Truth& t, double theta) {
    const double ti = read_time_s(theta, 60.0, t.accel_deg_s2) + kPollS / 2.0;  // latest
    const double angle_deg = 2.0 * t.positioning_error_arcsec * kArcsec +
                             std::abs(t.bias_deg_h) / 3600.0 * ti +
                             5.0 * t.bias_instability_deg_h / 3600.0 * ti +
                             5.0 * t.arw_deg_rt_h * std::sqrt(ti / 3600.0);
    const double counts = 1.5 + t.k_true() * angle_deg;
    return counts / (t.k_true() * theta);
}

// 7.1 with sim.yaml's noise as shipped (positioning ±0.08″, bias 0.002 °/h, bias instability
// 0.003 °/h, ARW 0.0005 °/√h) and the effects that would bias K switched off (non-linearity,
// tilt and wobble, rate-dependent error); a scale-factor error of 5 ppm to recover.
Truth k_truth() {
    Truth t;
    t.scale_factor_error_ppm = 5.0;
    t.nonlinearity_arcsec = 0.0;
    t.tilt_deg = 0.0;
    t.wobble_arcsec = 0.0;
    t.rate_error_ppm_per_100dps = 0.0;
    t.table_rate_error = 0.0;
    return t;
}

TEST(TruthRecovery, ScaleFactorWithinQuantisationPositioningAndNoise) {
    const Truth t = k_truth();
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "k-scale-factor.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    // Earth rate on the upright axis at 40°: Ωe·sin 40° = 15.041·0.6428 = 9.668 °/h.
    ASSERT_TRUE(r["K"]["earth_rate_corrected"].get<bool>());
    EXPECT_NEAR(r["K"]["earth_rate_deg_h"].get<double>(), t.earth_up_deg_h(), 1e-9);
    EXPECT_NEAR(t.earth_up_deg_h(), 9.668, 0.001);

    // K_true = 2768·(1 + 5·10⁻⁶) = 2768.01384 counts/°. K is the mean of the Kᵢ, so its bound
    // is the mean of the runs' bounds: with 1.5 counts in K·θᵢ = 2768·60 … 2768·360 counts
    // that is 1.5/2768·mean(1/θᵢ) = 3.7 ppm, plus ≈ 1 ppm of positioning and noise.
    double bound = 0.0;
    for (const double theta : kKStops) {
        bound += k_run_bound(t, theta) / static_cast<double>(kKStops.size());
    }
    EXPECT_GT(bound, 3e-6);
    EXPECT_LT(bound, 6e-6);  // "a few ppm"
    const double k = r["K"]["value"].get<double>();
    EXPECT_NEAR(k / t.k_true() - 1.0, 0.0, bound) << "K = " << k;
    note("K (counts/deg)", t.k_true(), k, bound * t.k_true());
    const auto ki = r["K"]["Ki"];
    ASSERT_EQ(ki.size(), kKStops.size());
    for (std::size_t i = 0; i < kKStops.size(); ++i) {
        EXPECT_NEAR(ki[i].get<double>() / t.k_true() - 1.0, 0.0, k_run_bound(t, kKStops[i]))
            << "run to " << kKStops[i] << "°";
    }
    // The 5 ppm are recovered: K_nominal itself is well outside the bound.
    EXPECT_GT(std::abs(k / t.k_nominal - 1.0), 5e-6 - bound);

    // Without the station (no latitude) the analysis cannot correct: each Kᵢ = Cᵢ/θᵢ carries
    // K·Ω·tᵢ/θᵢ, tᵢ the time from the zero to the reading (move θᵢ/60 + 0.5 s, the poll, 2 s
    // settle, 0.45 s to the triggers' mean): Ω·mean(tᵢ/θᵢ) = 9.668/3600·0.0368 s/° ≈ 99 ppm.
    const Outcome a = gyrocal({"analyze", (dir.path() / "session" / "raw.csv").string(), "--json"});
    ASSERT_EQ(a.code, cli::kExitOk) << a.err;
    const json u = json::parse(a.out);
    ASSERT_FALSE(u["K"]["earth_rate_corrected"].get<bool>());
    double offset = 0.0;
    double poll = 0.0;
    for (const double theta : kKStops) {
        const double ti = read_time_s(theta, 60.0, t.accel_deg_s2);
        offset += t.earth_up_deg_h() / 3600.0 * ti / theta / static_cast<double>(kKStops.size());
        poll += t.earth_up_deg_h() / 3600.0 * (kPollS / 2.0) / theta /
                static_cast<double>(kKStops.size());
    }
    EXPECT_GT(offset, 50e-6);  // tens of ppm: an error the correction must remove
    const double k_uncorrected = u["K"]["value"].get<double>();
    EXPECT_NEAR(k_uncorrected / t.k_true() - 1.0, offset, bound + poll)
        << "derived " << offset * 1e6 << " ppm";
    EXPECT_GT(std::abs(k_uncorrected / t.k_true() - 1.0), 10.0 * bound);
    note("K uncorrected offset (ppm)", offset * 1e6, (k_uncorrected / t.k_true() - 1.0) * 1e6,
         (bound + poll) * 1e6);
}

TEST(TruthRecovery, LinearityMatchesAnInjectedNonLinearity) {
    // A periodic non-linearity g(θ) = a·(1 − cos θ)/2 (a in ″, θ the table's angle from
    // the run's zero at 0°): Kᵢ = Cᵢ/(θᵢ + Ω·tᵢ) = K_true·(1 + g(θᵢ)/(θᵢ + Ω·tᵢ)). With
    // a = 200″: g/θ = a/3600 × (¼/60, ¾/120, 1/180, ¾/240, ¼/300, 0/360), max at 120° and min
    // (0) at 360°, so Kl ≈ 200/3600/160 ×100 = 0.0347 %.
    Truth t = k_truth();
    t.nonlinearity_arcsec = 200.0;
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "k-scale-factor.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    std::vector<double> k_expected;
    double worst_bound = 0.0;
    for (const double theta : kKStops) {
        const double g = t.nonlinearity_arcsec * kArcsec * (1.0 - std::cos(theta * kRad)) / 2.0;
        const double inertial =
            theta + t.earth_up_deg_h() / 3600.0 * read_time_s(theta, 60.0, t.accel_deg_s2);
        k_expected.push_back(t.k_true() * (1.0 + g / inertial));
        worst_bound = std::max(worst_bound, k_run_bound(t, theta));
    }
    const auto [lo, hi] = std::minmax_element(k_expected.begin(), k_expected.end());
    const double kl_expected = (*hi - *lo) / mean(k_expected) * 100.0;
    EXPECT_NEAR(kl_expected, 200.0 / 3600.0 / 160.0 * 100.0, 1e-3 * kl_expected);

    const auto ki = r["K"]["Ki"];
    ASSERT_EQ(ki.size(), kKStops.size());
    for (std::size_t i = 0; i < kKStops.size(); ++i) {
        EXPECT_NEAR(ki[i].get<double>() / k_expected[i] - 1.0, 0.0, k_run_bound(t, kKStops[i]))
            << "run to " << kKStops[i] << "°";
    }
    // The max and the min each move by at most the largest run bound (the 60° run's 1.5
    // counts in 166,000 ≈ 9 ppm, plus positioning and noise), the mean by far less: Kl within
    // 2·that ×100 % (≈ 0.002 % against 0.0347 %).
    const double kl = r["Kl"]["value"].get<double>();
    EXPECT_NEAR(kl, kl_expected, 2.0 * worst_bound * 100.0 * 1.001)
        << "derived " << kl_expected << " %";
    note("Kl (%)", kl_expected, kl, 2.0 * worst_bound * 100.0 * 1.001);
}

// ---- 7.3 Bs -----------------------------------------------------------------------------

TEST(TruthRecovery, ZeroDriftMatchesAnInjectedConstantBias) {
    // A constant bias b and nothing else (no noise, no tilt or wobble coupling): at rest on
    // the upright axis the instrument senses (Ω + b) with Ω = Ωe·sin φ, counts it with
    // K_true = K_nominal·(1 + s), and subtracts its own (tracking, same latitude) Ω, so its
    // angle output is M(t) = b_eff·t with b_eff = (1 + s)(Ω + b) − Ω = b + s·(Ω + b).
    // The 15 readings are Δ = 5 min apart: M is an arithmetic sequence with step b_eff·Δ,
    // whose Bessel deviation is b_eff·Δ·√(n(n + 1)/12) (the variance of 0…n−1 is
    // n(n + 1)/12 with n − 1 in the denominator), so with T = (n − 1)Δ:
    //   Bs = b_eff·√(n(n + 1)/12)/(n − 1) = b_eff·√20/14 = 0.31944·b_eff,
    // and the range-based figure (max − min)/T = b_eff exactly.
    Truth t = Truth::quiet();
    t.bias_deg_h = 0.02;
    t.scale_factor_error_ppm = 0.4;
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "zero-stability.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    constexpr int n = 15;
    constexpr double delta_s = 300.0;
    const double s = t.scale_factor_error_ppm * 1e-6;
    const double b_eff = t.bias_deg_h + s * (t.earth_up_deg_h() + t.bias_deg_h);
    const double bs_expected = b_eff * std::sqrt(n * (n + 1) / 12.0) / (n - 1);
    EXPECT_NEAR(bs_expected, 0.31944 * b_eff, 1e-5 * b_eff);

    const double span_h = (n - 1) * delta_s / 3600.0;  // 70 min (7.3 Decision)
    EXPECT_EQ(r["Bs"]["readings"].get<int>(), n);
    // The readings are 5 min apart, to well within one trigger spacing over the 14 intervals.
    EXPECT_NEAR(r["Bs"]["span_h"].get<double>(), span_h, 1e-3 / 3600.0);
    // Each reading is resolved to q = 1/(64·K) ° (≈ 0.02″): s moves by at most
    // q·√(n/(n − 1)), the range by 2q; over T = 70 min that is ≤ 0.02 % of Bs here.
    const double q_deg = t.resolution_arcsec() * kArcsec;
    EXPECT_NEAR(r["Bs"]["value"].get<double>(), bs_expected,
                q_deg * std::sqrt(n / (n - 1.0)) / span_h)
        << "derived " << bs_expected << " °/h";
    EXPECT_NEAR(r["Bs"]["range_based"].get<double>(), b_eff, 2.0 * q_deg / span_h)
        << "derived " << b_eff << " °/h";
    note("Bs (deg/h)", bs_expected, r["Bs"]["value"].get<double>(),
         q_deg * std::sqrt(n / (n - 1.0)) / span_h);
    note("Bs range-based (deg/h)", b_eff, r["Bs"]["range_based"].get<double>(),
         2.0 * q_deg / span_h);
    note("Bs span (h)", span_h, r["Bs"]["span_h"].get<double>(), 1e-3 / 3600.0);
}

// ---- 7.4/7.5 E and its uncertainty ---------------------------------------------------------

// The deterministic part of Eᵢ = Mᵢ − Sᵢ for a 0→θ run at rate v, pointing up, from the
// gyro model's θs (sim/physics gyro_model.hpp) — Sᵢ is the encoder, which reads the target θ:
//   θs = θ + g(θ) + tilt(θ) + ε-integral + ∫Ωs dt + b·t    (from the zero to the reading)
//     g(θ) = a·(1 − cos θ)/2                          periodic non-linearity
//     tilt(θ) = −(sin²ψ/8)·(sin 2(θ − α) − sin 2(0 − α))  A.4.2, first order
//     ε-integral = c·10⁻⁶/(100 °/s)·∫ω² dt           rate-dependent error over the trapezoid
//     Ωs = Ωe·[sin φ·(1 − τ²/2) + cos φ·τ_v(θ)]       Earth rate on the tilted sensitive axis,
//          τ_v = ψ·sin(θ + α) + w·cos(θ + α), τ² = ψ² + w² (tilt ψ and wobble w)
//   M = (1 + s)·θs − Ωc·t, Ωc the instrument's own compensation (tracking: Ωe·sin φc).
// What remains — the stops' positioning (|δ₁ − δ₀| ≤ 2p), the Gauss–Markov bias, the ARW
// and the 1/64-count resolution — is what U must cover.
double expected_e_arcsec(const Truth& t, double theta, double v) {
    const double a = t.accel_deg_s2;
    const double t_read = read_time_s(theta, v, a);
    const double sf = t.scale_factor_error_ppm * 1e-6;
    const double g = t.nonlinearity_arcsec * kArcsec * (1.0 - std::cos(theta * kRad)) / 2.0;
    const double psi = t.tilt_deg * kRad;
    const double alpha = t.tilt_azimuth_deg * kRad;
    const double s2 = std::sin(psi) * std::sin(psi);
    const double tilt =
        -(s2 / 8.0) * (std::sin(2.0 * (theta * kRad - alpha)) - std::sin(-2.0 * alpha)) / kRad;
    const double rate = t.rate_error_ppm_per_100dps * 1e-6 / 100.0 * omega2_integral(theta, v, a);
    const double w = t.wobble_arcsec * kArcsec * kRad;
    const double phi = t.latitude_deg * kRad;
    const double earth = simpson(
        [&](double time) {
            const double th = profile_angle(theta, v, a, time) * kRad + alpha;
            const double tv = psi * std::sin(th) + w * std::cos(th);
            return kEarthRateDegH / 3600.0 *
                   (std::sin(phi) * (1.0 - (psi * psi + w * w) / 2.0) + std::cos(phi) * tv);
        },
        0.0, t_read);
    const double bias = t.bias_deg_h / 3600.0 * t_read;
    const double comp =
        t.compensation == "none"
            ? 0.0
            : kEarthRateDegH * std::sin(t.compensation_latitude_deg * kRad) / 3600.0 * t_read;
    const double sensed = theta + g + tilt + rate + earth + bias;
    return ((1.0 + sf) * sensed - comp - theta) * 3600.0;
}

TEST(TruthRecovery, EveryDeviationIsWithinItsUncertaintyOfTheTruth) {
    // sim.yaml's noise as shipped, with larger systematic errors to recover: 3 ppm of scale
    // (3.9″ at 360°), 2″ of non-linearity, 1 ppm/(100 °/s) of rate error (0.76″ at 360°),
    // a 0.1° tilt leaning at 30°, wobble 0.2″, bias 0.002 °/h. U comes from the station's
    // Type B inputs (MPE 0.10″, ψ 0.1°, drift 0.005 °/h over 30 s) and R of these ten repeats.
    Truth t;
    t.scale_factor_error_ppm = 3.0;
    t.nonlinearity_arcsec = 2.0;
    t.rate_error_ppm_per_100dps = 1.0;
    t.tilt_azimuth_deg = 30.0;
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "repeatability.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    const double u = r["uncertainty"]["U_arcsec"].get<double>();
    EXPECT_EQ(r["uncertainty"]["k"].get<double>(), 2.0);
    EXPECT_GT(u, 0.2);
    EXPECT_LT(u, 0.5);
    const auto points = r["E"]["points"];
    ASSERT_EQ(points.size(), kEStops.size());
    double largest = 0.0;
    for (std::size_t i = 0; i < kEStops.size(); ++i) {
        ASSERT_EQ(points[i]["point_deg"].get<double>(), kEStops[i]);
        const double expected = expected_e_arcsec(t, kEStops[i], 60.0);
        const double measured = points[i]["E_arcsec"].get<double>();
        EXPECT_LE(std::abs(measured - expected), u)
            << kEStops[i] << "°: E = " << measured << "″, true " << expected << "″, U = " << u;
        largest = std::max(largest, std::abs(expected));
        note("E " + std::to_string(static_cast<int>(kEStops[i])) + " deg (arcsec)", expected,
             measured, u);
    }
    // The check has teeth: the injected deviation is many times U.
    EXPECT_GT(largest, 5.0 * u);
}

TEST(TruthRecovery, TheDerivedDeviationIsExactWithoutNoise) {
    // The same systematic errors with every random effect off (no positioning error, bias
    // instability or ARW): E then differs from the derivation only by the 1/64-count
    // resolution q ≈ 0.020″ and by the poll's ±0.025 s in tᵢ times the residual rate at rest
    // (the tilt-coupled Earth rate Ωe·cos φ·ψ ≈ 0.02″/s, and b): 0.001″. This checks the
    // derivation itself, which the test above trusts to within U.
    Truth t;
    t.scale_factor_error_ppm = 3.0;
    t.nonlinearity_arcsec = 2.0;
    t.rate_error_ppm_per_100dps = 1.0;
    t.tilt_azimuth_deg = 30.0;
    t.positioning_error_arcsec = 0.0;
    t.bias_instability_deg_h = 0.0;
    t.arw_deg_rt_h = 0.0;
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "position-deviation.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);
    const double rest_rate_arcsec_s =
        (t.earth_north_deg_h() * (t.tilt_deg + t.wobble_arcsec * kArcsec) * kRad +
         std::abs(t.bias_deg_h)) /
        3600.0 * 3600.0;
    const double tolerance = t.resolution_arcsec() + rest_rate_arcsec_s * kPollS / 2.0;
    const auto points = r["E"]["points"];
    ASSERT_EQ(points.size(), kEStops.size());
    for (std::size_t i = 0; i < kEStops.size(); ++i) {
        const double expected = expected_e_arcsec(t, kEStops[i], 60.0);
        const double measured = points[i]["E_arcsec"].get<double>();
        EXPECT_NEAR(measured, expected, tolerance) << kEStops[i] << "°";
        note("E noiseless " + std::to_string(static_cast<int>(kEStops[i])) + " deg", expected,
             measured, tolerance);
    }
}

// ---- 7.5 R ------------------------------------------------------------------------------

TEST(TruthRecovery, RepeatabilityIsConsistentWithTheInjectedNoise) {
    // Only two random effects: the table's positioning (each stop uniform within ±p, and a
    // run has two, the return to 0° it is zeroed at and its stop: δ₁ − δ₀, variance 2p²/3)
    // and the ARW N (°/√h), plus the angle output's resolution q. The systematic errors
    // (scale, non-linearity, rate error) are the same in every repeat and drop out of s.
    // For point i, with the reading the mean of 10 triggers at tⱼ = t_stop + 2 s + 0.1 s·j
    // after the zero, the ARW (a Wiener process from the zero) contributes
    // N²·(1/n²)·Σⱼ Σₖ min(tⱼ, tₖ); the resolution q²/12 for the zero plus q²/12/n for the
    // mean of n independently rounded triggers (the Earth rate moves θs ≈ 50 fine counts
    // between triggers). So σᵢ² = 2p²/3 + N²·V(tᵢ) + q²(1 + 1/n)/12.
    Truth t = Truth::quiet();
    t.positioning_error_arcsec = 0.08;
    t.arw_deg_rt_h = 0.001;
    t.scale_factor_error_ppm = 0.4;
    t.nonlinearity_arcsec = 0.5;
    t.rate_error_ppm_per_100dps = 0.3;
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "repeatability.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    // Bessel's s of 10 normal values: 9·s²/σ² ~ χ²(9). Two-sided at 99.9 % for all twelve
    // points together (Bonferroni: 0.1 %/24 in each tail of each point):
    //   s/σ ∈ [√(χ²₉(4.2·10⁻⁵)/9), √(χ²₉(1 − 4.2·10⁻⁵)/9)] ≈ [0.21, 1.79].
    // (ARW is Gaussian; the positioning difference is triangular, whose lighter tails only
    // narrow the spread of s.) When every point is in its band, R = max Rᵢ lies in
    // [max σᵢ·lo, max σᵢ·hi].
    constexpr double dof = 9.0;
    const double tail = 0.001 / 24.0;
    const double lo = std::sqrt(chi2_quantile(tail, dof) / dof);
    const double hi = std::sqrt(chi2_quantile(1.0 - tail, dof) / dof);
    EXPECT_NEAR(chi2_quantile(0.5, dof), 8.343, 0.001);  // the χ²₉ median, as tabulated
    EXPECT_NEAR(chi2_quantile(0.999, dof), 27.877, 0.001);

    const double p = t.positioning_error_arcsec;
    const double q = t.resolution_arcsec();
    const auto points = r["R"]["points"];
    ASSERT_EQ(points.size(), kEStops.size());
    double sigma_max = 0.0;
    for (std::size_t i = 0; i < kEStops.size(); ++i) {
        const double t_stop = move_time_s(kEStops[i], 60.0, t.accel_deg_s2) + kPollS / 2.0;
        double v = 0.0;
        for (int j = 0; j < kTriggers; ++j) {
            for (int k = 0; k < kTriggers; ++k) {
                v += std::min(j, k) * kTriggerSpacingS + t_stop + kSettleS;
            }
        }
        v /= kTriggers * kTriggers;                                        // s
        const double arw2 = t.arw_deg_rt_h * t.arw_deg_rt_h * v * 3600.0;  // ″² (N²/h·t·3600²)
        const double sigma =
            std::sqrt(2.0 * p * p / 3.0 + arw2 + q * q * (1.0 + 1.0 / kTriggers) / 12.0);
        sigma_max = std::max(sigma_max, sigma);
        ASSERT_EQ(points[i]["repeats"].get<int>(), 10);
        const double ri = points[i]["R_arcsec"].get<double>();
        EXPECT_GE(ri, sigma * lo) << kEStops[i] << "°: σ = " << sigma << "″";
        EXPECT_LE(ri, sigma * hi) << kEStops[i] << "°: σ = " << sigma << "″";
        std::printf("truth: R %3.0f deg: sigma %.4f  band [%.4f, %.4f]  measured %.4f\n",
                    kEStops[i], sigma, sigma * lo, sigma * hi, ri);
    }
    const double big_r = r["R"]["value"].get<double>();
    EXPECT_GE(big_r, sigma_max * lo);
    EXPECT_LE(big_r, sigma_max * hi);
    std::printf("truth: R: max sigma %.4f  band [%.4f, %.4f]  measured %.4f\n", sigma_max,
                sigma_max * lo, sigma_max * hi, big_r);
    // And the pooled view, tighter: Σᵢ 9·Rᵢ²/σᵢ² ~ χ²(108) — checked the same way at 99.9 %.
    double pooled = 0.0;
    for (std::size_t i = 0; i < kEStops.size(); ++i) {
        const double t_stop = move_time_s(kEStops[i], 60.0, t.accel_deg_s2) + kPollS / 2.0;
        double v = 0.0;
        for (int j = 0; j < kTriggers; ++j) {
            for (int k = 0; k < kTriggers; ++k) {
                v += std::min(j, k) * kTriggerSpacingS + t_stop + kSettleS;
            }
        }
        v /= kTriggers * kTriggers;
        const double sigma2 = 2.0 * p * p / 3.0 + t.arw_deg_rt_h * t.arw_deg_rt_h * v * 3600.0 +
                              q * q * (1.0 + 1.0 / kTriggers) / 12.0;
        const double ri = points[i]["R_arcsec"].get<double>();
        pooled += dof * ri * ri / sigma2;
    }
    const double pooled_dof = dof * static_cast<double>(kEStops.size());
    EXPECT_GE(pooled, chi2_quantile(0.0005, pooled_dof));
    EXPECT_LE(pooled, chi2_quantile(0.9995, pooled_dof));
    std::printf("truth: R pooled chi2(108) %.2f  band [%.2f, %.2f]\n", pooled,
                chi2_quantile(0.0005, pooled_dof), chi2_quantile(0.9995, pooled_dof));
}

// ---- 7.6 Cv -----------------------------------------------------------------------------

// What a 7.6/7.7 comparison can carry besides the injected effect: each reading's stop and
// zero (2p) and its resolution q, twice (the compared and the reference reading), relative to
// the smallest point (30°). In %.
double consistency_noise_percent(const Truth& t) {
    return 2.0 * (2.0 * t.positioning_error_arcsec + t.resolution_arcsec()) / (30.0 * 3600.0) *
           100.0;
}

Truth cv_truth(double c_ppm) {
    // Nothing but the rate-dependent error, a small positioning error and the resolution:
    // no noise (a 1 °/s run to 360° takes 6 min), no bias, exact Earth-rate compensation.
    Truth t = Truth::quiet();
    t.positioning_error_arcsec = 0.01;
    t.rate_error_ppm_per_100dps = c_ppm;
    return t;
}

TEST(TruthRecovery, RateConsistencyExposesAnInjectedRateDependentError) {
    // ε(ω) = c·10⁻⁶·|ω|/(100 °/s) adds c·10⁻⁸·∫ω² dt to each run: Mᵥ,ᵢ = θᵢ + c·10⁻⁸·I(θᵢ, v)
    // with I = vθ − v³/(3a) for a trapezoid, 2(aθ)^{3/2}/(3a) for a triangle (a = 120 °/s²:
    // at 250 and 300 °/s no run reaches its rate, so the cruise approximation c·(v − 60)/100
    // would be 3× too big). Cv = max |Mᵥ,ᵢ − M₆₀,ᵢ|/|M₆₀,ᵢ| ×100 %, the largest at 360° and
    // 250/300 °/s: c·10⁻⁸·(49,884 − 21,000)/360 ×100 = c·8.02·10⁻⁵ %.
    const Truth t = cv_truth(30.0);
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "rate-consistency.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    const double c = t.rate_error_ppm_per_100dps * 1e-6 / 100.0;
    const double a = t.accel_deg_s2;
    double cv_expected = 0.0;
    double worst_point = 0.0;
    for (const double v : kRates) {
        for (const double theta : kEStops) {
            const double m60 = theta + c * omega2_integral(theta, 60.0, a);
            const double mv = theta + c * omega2_integral(theta, v, a);
            const double rel = std::abs(mv - m60) / std::abs(m60) * 100.0;
            if (rel > cv_expected) {
                cv_expected = rel;
                worst_point = theta;
            }
        }
    }
    EXPECT_NEAR(cv_expected, 30.0 * 8.02e-5, 30.0 * 0.01e-5);
    const double tolerance = consistency_noise_percent(t);  // ≈ 7.5·10⁻⁵ % (3 % of Cv)
    EXPECT_NEAR(r["Cv"]["from_reference"].get<double>(), cv_expected, tolerance)
        << "derived " << cv_expected << " %";
    EXPECT_EQ(r["Cv"]["value"], r["Cv"]["from_reference"]);
    EXPECT_EQ(r["Cv"]["worst"]["point_deg"].get<double>(), worst_point);
    EXPECT_GT(cv_expected, 10.0 * tolerance);
    note("Cv (%)", cv_expected, r["Cv"]["from_reference"].get<double>(), tolerance);
}

TEST(TruthRecovery, RateConsistencyWithoutARateErrorIsAtTheNoiseLevel) {
    const Truth t = cv_truth(0.0);
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "rate-consistency.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);
    EXPECT_LE(r["Cv"]["from_reference"].get<double>(), consistency_noise_percent(t));
    note("Cv, c = 0 (%)", 0.0, r["Cv"]["from_reference"].get<double>(),
         consistency_noise_percent(t));
}

// ---- 7.7 Cg -----------------------------------------------------------------------------

Truth cg_truth(const std::string& compensation) {
    Truth t = Truth::quiet();
    t.positioning_error_arcsec = 0.01;
    t.compensation = compensation;
    t.compensation_pointing = "up";
    return t;
}

TEST(TruthRecovery, PointingConsistencyExposesACompensationForTheWrongPointing) {
    // The instrument always subtracts the upright Ωe·sin φ. Pointing north it senses Ωe·cos φ,
    // east 0, so the residual rates are Ωe(cos φ − sin φ) = 1.854 °/h and −Ωe·sin φ =
    // −9.668 °/h, integrated from the zero to the reading: M_g,ᵢ − M_up,ᵢ = Ω_g·tᵢ (everything
    // else is the same motion and cancels). Cg = max |Ω_g·tᵢ|/θᵢ ×100 %: east at 30°,
    // 9.668/3600 °/s × 3.475 s / 30° ×100 = 0.0311 %.
    const Truth t = cg_truth("fixed");
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "pointing-consistency.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);

    const double phi = t.latitude_deg * kRad;
    const std::vector<double> residual_deg_h{kEarthRateDegH * (std::cos(phi) - std::sin(phi)),
                                             -kEarthRateDegH * std::sin(phi)};  // north, east
    double cg_expected = 0.0;
    double worst_point = 0.0;
    for (const double omega : residual_deg_h) {
        for (const double theta : kEStops) {
            const double dm = omega / 3600.0 * read_time_s(theta, 60.0, t.accel_deg_s2);
            const double rel = std::abs(dm) / theta * 100.0;
            if (rel > cg_expected) {
                cg_expected = rel;
                worst_point = theta;
            }
        }
    }
    EXPECT_NEAR(cg_expected, 0.0311, 0.0001);
    // The poll (±0.025 s of tᵢ) on the east residual at 30°, plus the positioning and
    // resolution of the two readings.
    const double tolerance =
        t.earth_up_deg_h() / 3600.0 * (kPollS / 2.0) / 30.0 * 100.0 + consistency_noise_percent(t);
    EXPECT_NEAR(r["Cg"]["from_reference"].get<double>(), cg_expected, tolerance)
        << "derived " << cg_expected << " %";
    EXPECT_EQ(r["Cg"]["worst"]["condition"].get<std::string>(), "east");
    EXPECT_EQ(r["Cg"]["worst"]["point_deg"].get<double>(), worst_point);
    EXPECT_GT(cg_expected, 50.0 * tolerance);
    note("Cg (%)", cg_expected, r["Cg"]["from_reference"].get<double>(), tolerance);
}

TEST(TruthRecovery, PointingConsistencyWithTrackingCompensationIsAtTheNoiseLevel) {
    const Truth t = cg_truth("tracking");
    test::TempDir dir;
    const Outcome o = run_session(dir, t, "pointing-consistency.yaml");
    ASSERT_EQ(o.code, cli::kExitOk) << o.err;
    const json r = results(dir);
    EXPECT_LE(r["Cg"]["from_reference"].get<double>(), consistency_noise_percent(t));
    note("Cg, tracking (%)", 0.0, r["Cg"]["from_reference"].get<double>(),
         consistency_noise_percent(t));
}

}  // namespace
}  // namespace gyrocal::truth
