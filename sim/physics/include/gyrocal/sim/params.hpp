#pragma once
// The simulated station's true parameters. Every physical effect the specification measures
// has a knob here, with defaults that give a realistic ring-laser gyro goniometer on a
// clause 6.1 turntable; config/sim.yaml sets them, and tests read them back to check that the
// station recovers them.

#include <cstdint>

#include "gyrocal/api/pointing.hpp"

namespace gyrocal::sim {

struct TurntableParams {
    double max_rate_deg_s = 300.0;           // clause 6.1: 0–300 °/s
    double accel_deg_s2 = 120.0;             // acceleration limit of the trapezoidal profile
    double estop_decel_deg_s2 = 1200.0;      // braking on an emergency stop
    double positioning_error_arcsec = 0.08;  // each stop lands uniformly within ±this (6.1: ±0.1″)
    double rate_error = 2e-6;  // relative cruise-rate error bound (6.1: 1×10⁻⁵ over 360°)
    double in_position_window_arcsec = 0.5;
    double pointing_time_s = 20.0;   // time to re-point the axis (motorised)
    bool motorised_pointing = true;  // the sim's axis points itself, so 7.7 runs unattended
    Pointing initial_pointing = Pointing::up;
};

// How the instrument removes the Earth's rate from its angle output (clause 7, "Earth-rate
// compensation"). `tracking` knows the actual pointing; `fixed` always compensates for
// `pointing`, which is wrong once the axis is re-pointed: what 7.7 exposes.
struct EarthCompensation {
    enum class Mode { none, tracking, fixed };
    Mode mode = Mode::tracking;
    Pointing pointing = Pointing::up;  // for `fixed`
    double latitude_deg = 40.0;        // what the instrument believes
};

// The noise terms of IEEE Std 952 Annex C / IEEE Std 647 (sim.gyro.noise, issue 27 item 5), each
// read back by the Allan-deviation slope method: N on the −1/2 line, B from the flat floor
// (0.664·B), K on the +1/2 line, Q on the −1 line. When `given`, they are the gyro's whole
// random noise: arw_deg_rt_h takes N and the Gauss–Markov bias is off.
struct GyroNoise {
    bool given = false;
    double arw_deg_sqrt_h = 0.0;          // N: white rate noise, angle random walk
    double bias_instability_deg_h = 0.0;  // B: flicker (1/f) rate noise
    double rrw_deg_h_sqrt_h = 0.0;        // K: rate random walk
    double quantization_counts = 0.0;     // a white angle error uniform over this many counts
};

struct GyroParams {
    double k_nominal = 2768.0;            // the instrument's configured scale factor, counts/°
    double scale_factor_error_ppm = 0.4;  // K_true = k_nominal·(1 + this·10⁻⁶)
    double nonlinearity_arcsec = 0.5;  // A of the periodic error A·(1 − cos θ)/2, θ absolute
    double bias_deg_h = 0.002;         // constant residual bias
    double bias_instability_deg_h = 0.003;  // Gauss–Markov steady-state σ
    double bias_correlation_s = 600.0;      // Gauss–Markov correlation time τ
    double arw_deg_rt_h = 0.0005;           // angle random walk, °/√h
    double tilt_deg = 0.1;                  // ψ between sensitive plane and table plane (A.4.2)
    double tilt_azimuth_deg = 0.0;          // table angle at which the tilt leans
    double wobble_arcsec = 0.2;  // axis wobble (6.1: ≤ 0.3″), tilting the axis once per turn
    double rate_error_ppm_per_100dps = 0.3;  // integration error ε(ω) = this·10⁻⁶·|ω|/100 °/s
    int counter_bits = 32;                   // the DAQ's counter wraps at 2^bits (16 or 32)
    std::uint32_t counter_start = 0;  // counter value at power-on (near 2^bits to test wraps)
    int interpolation = 64;           // fringe interpolator: angle output resolves 1/N count
    double stream_rate_hz = 200.0;    // streamed sample rate
    EarthCompensation compensation;
    GyroNoise noise;
};

struct SiteParams {
    double latitude_deg = 40.0;
    bool earth_rotation = true;  // false: a non-rotating Earth, to test other effects alone
};

struct EnvironmentParams {
    double temperature_c = 20.0;
    double temperature_drift_c_h = 0.05;  // slow linear drift
    double temperature_swing_c = 0.1;     // amplitude of a daily-like swing
    double temperature_swing_period_s = 4.0 * 3600.0;
    double humidity_pct = 45.0;
    double humidity_drift_pct_h = 0.2;
};

}  // namespace gyrocal::sim
