#pragma once
// Truth recovery (issue 5, "What it must show"): the simulator's injected parameters, a
// station file made from them, a session run in-process with `gyrocal run`, and the motion
// and statistics formulas the tests derive their expectations from. Nothing here reads a
// run's output to make an expectation: every expected value comes from `Truth` and from the
// procedure's stated timing.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/cli/cli.hpp"
#include "temp_file.hpp"

namespace gyrocal::truth {

using json = nlohmann::json;

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kRad = kPi / 180.0;                            // rad per degree
inline constexpr double kEarthRateDegH = 7.292115e-5 / kRad * 3600.0;  // Ωe = 15.041 °/h
inline constexpr double kArcsec = 1.0 / 3600.0;                        // degrees per arcsecond

// The procedures' timing (procedures/clause7/*.yaml) and the runner's (RunnerOptions):
// a move is detected at rest on a status poll every 0.05 s, then the procedure settles 2 s and
// takes a 1 s sample as 10 triggers 0.1 s apart (their mean time 0.45 s after the first).
inline constexpr double kPollS = 0.05;
inline constexpr double kSettleS = 2.0;
inline constexpr int kTriggers = 10;
inline constexpr double kTriggerSpacingS = 0.1;
inline constexpr double kWindowMeanS = (kTriggers - 1) * kTriggerSpacingS / 2.0;  // 0.45 s

// The sim: section of a station file, with config/sim.yaml's values as defaults. A test sets
// the effect under study and switches off the ones that would blur it.
struct Truth {
    std::uint64_t seed = 20261213;
    double latitude_deg = 40.0;
    // sim.turntable
    double max_rate_deg_s = 300.0;
    double accel_deg_s2 = 120.0;
    double positioning_error_arcsec = 0.08;  // each stop uniform within ±p
    double table_rate_error = 2.0e-6;
    double wobble_arcsec = 0.2;
    // sim.gyro
    double k_nominal = 2768.0;
    double scale_factor_error_ppm = 0.4;
    double nonlinearity_arcsec = 0.5;
    double bias_deg_h = 0.002;
    double bias_instability_deg_h = 0.003;
    double bias_correlation_s = 600.0;
    double arw_deg_rt_h = 0.0005;
    double tilt_deg = 0.1;
    double tilt_azimuth_deg = 0.0;
    double rate_error_ppm_per_100dps = 0.3;
    int interpolation = 64;
    std::string compensation = "tracking";  // none / tracking / fixed
    std::string compensation_pointing = "up";
    double compensation_latitude_deg = 40.0;

    double k_true() const { return k_nominal * (1.0 + scale_factor_error_ppm * 1e-6); }
    // The angle output's resolution, 1/interpolation count, in arcsec.
    double resolution_arcsec() const { return 1.0 / (interpolation * k_nominal) * 3600.0; }
    // Ωe·sin φ, the Earth rate on an upright axis, °/h.
    double earth_up_deg_h() const { return kEarthRateDegH * std::sin(latitude_deg * kRad); }
    double earth_north_deg_h() const { return kEarthRateDegH * std::cos(latitude_deg * kRad); }

    // No noise and no effect but the ones a test switches back on.
    static Truth quiet() {
        Truth t;
        t.positioning_error_arcsec = 0.0;
        t.table_rate_error = 0.0;
        t.wobble_arcsec = 0.0;
        t.scale_factor_error_ppm = 0.0;
        t.nonlinearity_arcsec = 0.0;
        t.bias_deg_h = 0.0;
        t.bias_instability_deg_h = 0.0;
        t.arw_deg_rt_h = 0.0;
        t.tilt_deg = 0.0;
        t.rate_error_ppm_per_100dps = 0.0;
        return t;
    }
};

// config/sim.yaml's station part (the Type B inputs of Appendix A as stated there) with the
// sim: section of `t`. No servers: section: the sim devices are in-process, and the loader
// only resolves (never opens) the protocol files its servers would use.
inline std::string station_yaml(const Truth& t) {
    std::ostringstream y;
    y.precision(17);
    y << "station: { name: gyrocal truth-recovery station }\n"
      << "site: { latitude_deg: " << t.latitude_deg << " }\n"
      << "turntable:\n"
      << "  mpe_arcsec: 0.10\n"
      << "  model: gyrocal-sim turntable\n"
      << "  driver: { type: sim-turntable }\n"
      << "gyro:\n"
      << "  tilt_deg: 0.1\n"
      << "  drift_deg_h: 0.005\n"
      << "  driver: { type: sim-gyro }\n"
      << "trigger: { driver: { type: sim-trigger } }\n"
      << "environment: { driver: { type: sim-environment } }\n"
      << "procedure: { max_read_delay_s: 30 }\n"
      << "sim:\n"
      << "  seed: " << t.seed << "\n"
      << "  turntable:\n"
      << "    max_rate_deg_s: " << t.max_rate_deg_s << "\n"
      << "    accel_deg_s2: " << t.accel_deg_s2 << "\n"
      << "    positioning_error_arcsec: " << t.positioning_error_arcsec << "\n"
      << "    rate_error: " << t.table_rate_error << "\n"
      << "    wobble_arcsec: " << t.wobble_arcsec << "\n"
      << "    motorised_pointing: true\n"
      << "    initial_pointing: up\n"
      << "  gyro:\n"
      << "    k_nominal: " << t.k_nominal << "\n"
      << "    scale_factor_error_ppm: " << t.scale_factor_error_ppm << "\n"
      << "    nonlinearity_arcsec: " << t.nonlinearity_arcsec << "\n"
      << "    bias_deg_h: " << t.bias_deg_h << "\n"
      << "    bias_instability_deg_h: " << t.bias_instability_deg_h << "\n"
      << "    bias_correlation_s: " << t.bias_correlation_s << "\n"
      << "    arw_deg_rt_h: " << t.arw_deg_rt_h << "\n"
      << "    tilt_deg: " << t.tilt_deg << "\n"
      << "    tilt_azimuth_deg: " << t.tilt_azimuth_deg << "\n"
      << "    rate_error_ppm_per_100dps: " << t.rate_error_ppm_per_100dps << "\n"
      << "    interpolation: " << t.interpolation << "\n"
      << "    compensation: { mode: " << t.compensation << ", pointing: " << t.compensation_pointing
      << ", latitude_deg: " << t.compensation_latitude_deg << " }\n";
    return y.str();
}

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct Outcome {
    int code = 0;
    std::string out;
    std::string err;
};

inline Outcome gyrocal(const std::vector<std::string>& args) {
    std::ostringstream out;
    std::ostringstream err;
    const int code = cli::run(args, out, err);
    return {code, out.str(), err.str()};
}

// Runs procedures/clause7/<procedure> on the station made from `t`, in virtual time, into
// dir/session; returns the command's outcome (results.json and raw.csv are in dir/session).
inline Outcome run_session(const test::TempDir& dir, const Truth& t, const std::string& procedure) {
    const auto station = dir.write("station.yaml", station_yaml(t));
    const auto out = dir.path() / "session";
    return gyrocal({"run", "--station", station.string(), "--procedure",
                    std::string{GYROCAL_SOURCE_DIR} + "/procedures/clause7/" + procedure, "--out",
                    out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
}

inline json results(const test::TempDir& dir) {
    return json::parse(slurp(dir.path() / "session" / "results.json"));
}

// One line per check on standard output (ctest --output-on-failure, or the test binary):
// what was derived, what the station measured, and the tolerance.
inline void note(const std::string& what, double derived, double measured, double tolerance) {
    std::printf("truth: %-28s derived %.10g  measured %.10g  tolerance %.3g\n", what.c_str(),
                derived, measured, tolerance);
}

// ---- The turntable's trapezoidal move (sim/physics turntable_model.cpp, docs/simulator.md
// "Physics"): from rest to rest over θ at cruise rate v with acceleration a; a move shorter than
// v²/a is triangular, peaking at √(aθ).

inline double move_time_s(double theta, double v, double a) {
    return theta >= v * v / a ? theta / v + v / a : 2.0 * std::sqrt(theta / a);
}

// ∫ω² dt over the move: cruise v²·(θ − v²/a)/v plus two ramps of ∫(a·t)² dt = v³/(3a) each,
// i.e. v·θ − v³/(3a); triangular: 2·(aθ)^{3/2}/(3a).
inline double omega2_integral(double theta, double v, double a) {
    if (theta >= v * v / a) {
        return v * theta - v * v * v / (3.0 * a);
    }
    const double peak = std::sqrt(a * theta);
    return 2.0 * peak * peak * peak / (3.0 * a);
}

// Table angle t seconds after the start of the move (held at θ after the stop).
inline double profile_angle(double theta, double v, double a, double t) {
    const double total = move_time_s(theta, v, a);
    if (t >= total) {
        return theta;
    }
    const double peak = theta >= v * v / a ? v : std::sqrt(a * theta);
    const double ramp = peak / a;
    if (t < ramp) {
        return 0.5 * a * t * t;
    }
    if (t < total - ramp) {
        return 0.5 * peak * ramp + peak * (t - ramp);
    }
    const double left = total - t;
    return theta - 0.5 * a * left * left;
}

// Time from the run's zero (both readings zeroed, then the move commanded at once) to the
// reading: the move, detected on the next status poll (0 … 0.05 s late), the 2 s settle and
// the mean of the sample's trigger times. The midpoint; ± kPollS/2 covers the poll.
inline double read_time_s(double theta, double v, double a) {
    return move_time_s(theta, v, a) + kPollS / 2.0 + kSettleS + kWindowMeanS;
}

// Simpson's rule, n even.
template <class F>
double simpson(F&& f, double from, double to, int n = 2000) {
    const double h = (to - from) / n;
    double s = f(from) + f(to);
    for (int i = 1; i < n; ++i) {
        s += (i % 2 == 1 ? 4.0 : 2.0) * f(from + i * h);
    }
    return s * h / 3.0;
}

// ---- χ² quantiles for the repeatability band: P(k/2, x/2), the regularised lower incomplete
// gamma function by its power series (converges for every x), and its inverse by bisection.

inline double chi2_cdf(double x, double dof) {
    if (x <= 0.0) {
        return 0.0;
    }
    const double a = dof / 2.0;
    const double z = x / 2.0;
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 1000 && term > sum * 1e-17; ++n) {
        term *= z / (a + n);
        sum += term;
    }
    return std::exp(a * std::log(z) - z - std::lgamma(a)) * sum;
}

inline double chi2_quantile(double p, double dof) {
    double lo = 0.0;
    double hi = 10.0 * dof + 100.0;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (chi2_cdf(mid, dof) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

inline double mean(const std::vector<double>& v) {
    double s = 0.0;
    for (const double x : v) {
        s += x;
    }
    return s / static_cast<double>(v.size());
}

// Bessel (n − 1) standard deviation.
inline double bessel_sd(const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0.0;
    for (const double x : v) {
        s += (x - m) * (x - m);
    }
    return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace gyrocal::truth
