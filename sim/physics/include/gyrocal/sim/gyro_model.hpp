#pragma once
// The instrument under test: an optical gyro on the table, sensing rotation in inertial space
// about its sensitive axis, with the errors clause 7 measures. Pure physics, no I/O.
//
// Sensed inertial angle since power-on (degrees):
//   θs(t) = A(θ(t)) − A(θ(0))                 path-independent part, θ the table's angle
//         + ∫ ε(ω)·ω dt                        rate-dependent integration error (7.6)
//         + ∫ Ωs(θ, pointing) dt               Earth rate on the sensitive axis (7.7)
//         + ∫ (b₀ + b_GM(t)) dt + ARW(t)       bias, bias instability, angle random walk (7.3)
//   A(θ) = θ − (sin²ψ/8)·sin 2(θ − α)          tilt ψ, first order of the A.4.2 ellipse model
//          + a_nl·(1 − cos θ)/2                periodic non-linearity (7.2)
//   ε(ω) = c·|ω|/(100 °/s)
//   Ωs   = Ωe·[(â·ê)(1 − |τ|²/2) + τ_u(û·ê) + τ_v(v̂·ê)]: â the pointing axis, τ the tilt and
//          wobble of the sensitive axis off it, turning with the table
// Counts: C = ⌊K_true·θs⌋, K_true = K_nominal·(1 + sf error). The DAQ's counter register is
// free-running from power-on and wraps at 2^bits; its angle output is relative to its last
// zero, resolved to 1/interpolation of a count, less its own Earth-rate compensation.
//
// sim.gyro.noise (issue 27 item 5) adds, on the same grid: the bias instability B as flicker
// noise, a sum of Gauss–Markov terms with correlation times a factor 4 apart (Σ of Lorentzians
// ≈ the 1/f PSD B²/(2πf) of IEEE Std 952 C.2 between them, gyro_model.cpp); the rate random walk K;
// and a white angle error uniform over quantization_counts counts, drawn per grid point (Q =
// q/√12).
//
// Noise (GM bias, ARW) lives on a fixed 10 ms grid, drawn from counter-based random streams,
// so a reading at time t is the same however the model was queried before.

#include <array>
#include <cstdint>

#include "gyrocal/api/pointing.hpp"
#include "gyrocal/sim/params.hpp"
#include "gyrocal/sim/random.hpp"
#include "gyrocal/sim/turntable_model.hpp"

namespace gyrocal::sim {

struct GyroReading {
    double t = 0.0;
    std::int64_t counts_total = 0;  // whole counts since power-on (unwrapped truth)
    std::uint32_t counter = 0;      // the DAQ's wrapping counter register
    double angle_deg = 0.0;         // the instrument's angle output since its last zero
    double sensed_deg = 0.0;        // truth: inertial angle sensed since the last zero
};

class GyroModel {
  public:
    GyroModel(const GyroParams& gyro, const SiteParams& site, std::uint64_t seed);

    // Integrates from the current time to t (t ≥ now()) along the table's motion.
    void advance(double t, const TurntableModel& table);
    double now() const { return t_; }

    void zero();  // the DAQ's zero at now(): angle output restarts at 0
    GyroReading reading() const;

    // Truth, for tests and for the station's own checks.
    double k_true() const { return k_true_; }
    double sensed_total_deg() const;  // θs since power-on
    double bias_deg_h() const;        // b₀ + b_GM at now()
    // Ωs at a table angle for a pointing, °/h (the deterministic part of the rate).
    double earth_rate_sensed_deg_h(Pointing pointing, double table_angle_deg) const;
    double compensation_rate_deg_h(Pointing actual) const;  // what the instrument subtracts
    const GyroParams& params() const { return params_; }

    // Fault injection: move the counter so that it wraps `counts_before_wrap` counts from now.
    void set_counter_near_wrap(std::uint32_t counts_before_wrap);

  private:
    double path_independent(double theta_deg) const;  // A(θ)
    void integrate_segment(const TurntableModel::Segment& s, Pointing pointing);
    void advance_noise(double t);
    double noise_angle(double t) const;  // ∫ b_GM dt + ARW at t (t within the current grid cell)

    GyroParams params_;
    SiteParams site_;
    CounterRng rng_;
    double k_true_;
    double t_ = 0.0;
    double theta_now_ = 0.0;    // table angle at t_
    double theta_start_ = 0.0;  // table angle at power-on
    bool started_ = false;
    double integral_deg_ = 0.0;  // rate error + Earth rate + constant bias, integrated
    double comp_deg_ = 0.0;      // the instrument's own Earth-rate compensation, integrated
    Pointing pointing_now_ = Pointing::up;

    // Noise grid state at index k_ (time k_·dt): GM bias (°/s), its integral and the ARW.
    std::uint64_t k_ = 0;
    double b_k_ = 0.0;
    double b_int_k_ = 0.0;
    double arw_k_ = 0.0;
    double b_next_ = 0.0;  // at k_ + 1, drawn ahead for interpolation
    // The parts of b at k_ + 1 (b_next_ is their sum): the legacy GM, sim.gyro.noise's flicker
    // terms and its rate random walk, each °/s.
    static constexpr std::size_t kFlickerTerms = 12;
    double gm_next_ = 0.0;
    std::array<double, kFlickerTerms> flicker_next_{};
    std::array<double, kFlickerTerms> flicker_phi_{};    // e^(−dt/τⱼ), drawn once
    std::array<double, kFlickerTerms> flicker_drive_{};  // σ·√(1 − φⱼ²)
    double rrw_next_ = 0.0;
    // Draws the parts at grid index k from those at k − 1 and sums them into b_next_.
    void draw_rate_noise(std::uint64_t k);
    double quantization_deg(double t) const;
    double arw_next_ = 0.0;

    // At the last zero.
    double zero_sensed_ = 0.0;
    std::int64_t zero_fine_ = 0;
    double zero_comp_ = 0.0;
    std::int64_t counter_offset_ = 0;
};

}  // namespace gyrocal::sim
