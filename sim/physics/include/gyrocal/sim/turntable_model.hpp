#pragma once
// The simulated low-speed turntable: a trapezoidal motion profile (rate and acceleration
// limits), a positioning error per stop, a cruise-rate error, axis pointing, and the status a
// controller reports. Pure physics: no I/O, no clock. Time is seconds of station time, passed
// in by the caller (SimStation), always non-decreasing.
//
// Angles: `true_angle` is the mechanical angle of the table in inertial-free table
// coordinates, unwrapped (two turns = 720°). `position` is what the controller reports: the
// encoder reading relative to the last zero. At each stop the table lands δ off its target
// (|δ| ≤ positioning_error_arcsec) while the encoder reads the target, which is the positioning
// error of clause 6.1 as the reference standard sees it.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/pointing.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/sim/params.hpp"
#include "gyrocal/sim/random.hpp"

namespace gyrocal::sim {

// The status bits as docs/protocols.md "Protocols" defines them.
struct TurntableStatus {
    bool ready = true;  // accepts a motion command now: remote, no fault, at rest, not re-pointing
    bool moving = false;  // the axis turns (a move, a spin, braking) or a stalled move is pending
    bool in_position =
        true;  // the last move ran to its end, at rest in its window, not re-pointing
    bool fault = false;
    bool estop = false;
    bool remote = true;  // under host control (false: the local panel has the table)
    bool pointing_busy = false;
    std::uint16_t fault_code = 0;  // kFault* below

    std::uint16_t bits() const;  // bit 0 ready … bit 6 pointing_busy, as the register map says
};

inline constexpr std::uint16_t kFaultNone = 0;
inline constexpr std::uint16_t kFaultDrive = 1;      // drive amplifier fault
inline constexpr std::uint16_t kFaultEstop = 2;      // emergency stop
inline constexpr std::uint16_t kFaultFollowing = 3;  // stalled: following error

class TurntableModel {
  public:
    TurntableModel(const TurntableParams& params, std::uint64_t seed);

    // Commands, each at time t (the current station time). A refused command changes nothing
    // and says why: Errc::invalid_argument for a parameter it cannot take (checked first,
    // whatever the state), Errc::invalid_state for a state it cannot act in (under the local
    // panel, moving, re-pointing), Errc::fault while faulted or e-stopped.
    Result<void> move_to(double t, double target_deg, double rate_deg_s);
    Result<void> move_by(double t, double delta_deg, double rate_deg_s);
    Result<void> spin(double t, double rate_deg_s);  // constant rate, either sign; 0 = stop
    Result<void> stop(double t);                     // controlled deceleration
    void emergency_stop(double t);                   // brake hard and latch the e-stop
    Result<void> clear_fault(double t);              // fails while the e-stop button is held
    Result<void> zero(double t);                     // position reads 0 here; only at rest
    Result<void> set_pointing(double t, Pointing pointing);

    // Fault injection (sim control, tests).
    void inject_stall(double t);        // the table stops where it is; status keeps "moving"
    void inject_drive_fault(double t);  // stops, fault bit, kFaultDrive
    void inject_short_of_position(double arcsec);  // the next stop lands this far short
    void press_estop(double t);                    // the physical button: e-stop until released
    void release_estop();
    // The panel's local/remote key: false hands the table to the local panel, where every
    // command but a stop and the e-stop is refused (Errc::invalid_state; the latch still
    // works: it is no command to the axis).
    void set_remote(bool remote) { remote_ = remote; }

    // State at time t (t ≥ the last command's time).
    double true_angle(double t) const;  // deg, unwrapped mechanical angle
    double rate(double t) const;        // deg/s, true
    double position(double t) const;    // deg, reported, relative to the zero
    TurntableStatus status(double t) const;
    Pointing pointing(double t) const;         // the current pointing (the new one once re-pointed)
    double target() const { return target_; }  // reported target of the last move
    double pointing_change_time() const { return pointing_done_; }
    // When the current motion ends (∞ while spinning, t itself at rest).
    double motion_end() const;
    std::uint64_t moves() const { return moves_; }

    // Discards motion history before t (SimStation calls it once the gyro has integrated).
    void forget_before(double t);

    const TurntableParams& params() const { return params_; }

    // One piece of the motion: constant acceleration on [t0, t1).
    struct Segment {
        double t0 = 0.0;
        double t1 = 0.0;
        double theta0 = 0.0;
        double omega0 = 0.0;
        double accel = 0.0;
        double theta_at(double t) const;
        double omega_at(double t) const;
    };
    // Motion segments overlapping [from, to), for the gyro's integration.
    std::vector<Segment> segments(double from, double to) const;

  private:
    Result<void> check_move_rate(double rate_deg_s) const;
    Result<void> check_remote() const;
    Result<void> check_can_move(double t) const;
    void plan_move(double t, double true_target, double rate_deg_s);
    void plan_ramp(double t, double omega_target, double accel);
    void halt(double t);  // stop dead where the table is at t
    const Segment* segment_at(double t) const;
    double delta_at(double t) const;  // positioning error interpolated over the move

    TurntableParams params_;
    CounterRng rng_;
    std::vector<Segment> plan_;  // contiguous, from the oldest kept time on
    double rest_theta_ = 0.0;    // where the table rests after the plan (when not spinning)
    bool spinning_ = false;      // last segment runs forever at constant rate

    double zero_offset_ = 0.0;  // reported = true − δ − zero_offset
    double delta_prev_ = 0.0;   // positioning error of the previous stop
    double delta_next_ = 0.0;   // of the stop in progress
    double move_t0_ = 0.0;
    double move_t1_ = 0.0;
    double target_ = 0.0;
    bool positioned_ = true;  // the last move ran to its end (or the table was zeroed)
    bool remote_ = true;
    std::optional<double> short_by_arcsec_;
    std::uint64_t moves_ = 0;

    bool stalled_ = false;
    bool drive_fault_ = false;
    bool estop_latched_ = false;
    bool estop_button_ = false;
    double stall_t_ = 0.0;
    Pointing pointing_;
    Pointing pointing_next_;
    double pointing_done_ = 0.0;  // time the re-pointing completes
};

}  // namespace gyrocal::sim
