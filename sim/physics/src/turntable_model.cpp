#include "gyrocal/sim/turntable_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace gyrocal::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kArcsec = 1.0 / 3600.0;
// A stalled table raises a following-error fault after this long.
constexpr double kStallFaultAfterS = 2.0;
}  // namespace

std::uint16_t TurntableStatus::bits() const {
    std::uint16_t b = 0;
    const bool flags[] = {ready, moving, in_position, fault, estop, remote, pointing_busy};
    for (std::size_t i = 0; i < std::size(flags); ++i) {
        if (flags[i]) {
            b = static_cast<std::uint16_t>(b | (1U << i));
        }
    }
    return b;
}

double TurntableModel::Segment::theta_at(double t) const {
    const double dt = t - t0;
    return theta0 + omega0 * dt + 0.5 * accel * dt * dt;
}

double TurntableModel::Segment::omega_at(double t) const {
    return omega0 + accel * (t - t0);
}

TurntableModel::TurntableModel(const TurntableParams& params, std::uint64_t seed)
    : params_(params),
      rng_(seed),
      pointing_(params.initial_pointing),
      pointing_next_(params.initial_pointing) {}

const TurntableModel::Segment* TurntableModel::segment_at(double t) const {
    for (const auto& s : plan_) {
        if (t >= s.t0 && t < s.t1) {
            return &s;
        }
    }
    return nullptr;
}

double TurntableModel::true_angle(double t) const {
    if (const Segment* s = segment_at(t)) {
        return s->theta_at(t);
    }
    // At rest: before the first kept segment, in a gap (the next segment starts where the
    // table rests), or after the plan.
    for (const auto& s : plan_) {
        if (t < s.t0) {
            return s.theta0;
        }
    }
    return rest_theta_;
}

double TurntableModel::rate(double t) const {
    const Segment* s = segment_at(t);
    return s != nullptr ? s->omega_at(t) : 0.0;
}

double TurntableModel::motion_end() const {
    if (spinning_) {
        return kInf;
    }
    return plan_.empty() ? -kInf : plan_.back().t1;
}

double TurntableModel::delta_at(double t) const {
    if (t <= move_t0_) {
        return delta_prev_;
    }
    if (t >= move_t1_ || move_t1_ <= move_t0_) {
        return delta_next_;
    }
    const double f = (t - move_t0_) / (move_t1_ - move_t0_);
    return delta_prev_ + f * (delta_next_ - delta_prev_);
}

double TurntableModel::position(double t) const {
    return true_angle(t) - zero_offset_ - delta_at(t);
}

Pointing TurntableModel::pointing(double t) const {
    return t >= pointing_done_ ? pointing_next_ : pointing_;
}

TurntableStatus TurntableModel::status(double t) const {
    TurntableStatus s;
    const bool in_motion = t < motion_end();
    const bool stall_fault = stalled_ && t - stall_t_ >= kStallFaultAfterS;
    s.estop = estop_latched_ || estop_button_;
    s.fault = drive_fault_ || s.estop || stall_fault;
    s.fault_code = drive_fault_  ? kFaultDrive
                   : s.estop     ? kFaultEstop
                   : stall_fault ? kFaultFollowing
                                 : kFaultNone;
    s.pointing_busy = t < pointing_done_;
    s.moving = in_motion || (stalled_ && !stall_fault);
    s.remote = remote_;
    s.in_position = positioned_ && !s.moving && !spinning_ && !s.pointing_busy &&
                    std::abs(position(t) - target_) <= params_.in_position_window_arcsec * kArcsec;
    s.ready = s.remote && !s.fault && !s.moving && !s.pointing_busy;
    return s;
}

Result<void> TurntableModel::check_move_rate(double rate_deg_s) const {
    if (!(rate_deg_s > 0.0) || rate_deg_s > params_.max_rate_deg_s) {
        char text[96];
        std::snprintf(text, sizeof text, "rate %g deg/s outside (0, %g]", rate_deg_s,
                      params_.max_rate_deg_s);
        return make_error(Errc::invalid_argument, text);
    }
    return {};
}

Result<void> TurntableModel::check_remote() const {
    if (!remote_) {
        return make_error(Errc::invalid_state, "table under local control (remote is off)");
    }
    return {};
}

Result<void> TurntableModel::check_can_move(double t) const {
    if (auto r = check_remote(); !r) {
        return r;
    }
    const TurntableStatus s = status(t);
    if (s.estop) {
        return make_error(Errc::fault, "emergency stop latched: clear it first");
    }
    if (s.fault || stalled_) {
        return make_error(Errc::fault, "table faulted (code " + std::to_string(s.fault_code) +
                                           "): clear the fault first");
    }
    if (s.moving) {
        return make_error(Errc::invalid_state, "table is moving");
    }
    if (s.pointing_busy) {
        return make_error(Errc::invalid_state, "axis is being re-pointed");
    }
    return {};
}

void TurntableModel::forget_before(double t) {
    std::erase_if(plan_, [t](const Segment& s) { return s.t1 <= t; });
}

void TurntableModel::halt(double t) {
    const double theta = true_angle(t);
    // Truncate the plan at t; the table rests at theta from then on.
    std::erase_if(plan_, [t](const Segment& s) { return s.t0 >= t; });
    for (auto& s : plan_) {
        s.t1 = std::min(s.t1, t);
    }
    rest_theta_ = theta;
    spinning_ = false;
    move_t1_ = std::min(move_t1_, t);
}

void TurntableModel::plan_ramp(double t, double omega_target, double accel) {
    const double theta = true_angle(t);
    const double omega = rate(t);
    halt(t);
    const double dt = std::abs(omega_target - omega) / accel;
    double t_end = t;
    double theta_end = theta;
    if (dt > 0.0) {
        const Segment ramp{t, t + dt, theta, omega, omega_target > omega ? accel : -accel};
        plan_.push_back(ramp);
        t_end = ramp.t1;
        theta_end = ramp.theta_at(ramp.t1);
    }
    if (omega_target != 0.0) {
        plan_.push_back(Segment{t_end, kInf, theta_end, omega_target, 0.0});
        spinning_ = true;
    } else {
        rest_theta_ = theta_end;
        spinning_ = false;
    }
}

void TurntableModel::plan_move(double t, double true_target, double rate_deg_s) {
    const double theta0 = true_angle(t);
    halt(t);
    const double distance = std::abs(true_target - theta0);
    const double sign = true_target >= theta0 ? 1.0 : -1.0;
    // 6.1 rate error: the cruise rate is off by a relative error drawn per move.
    const double v = rate_deg_s * (1.0 + rng_.symmetric(Stream::rate, moves_, params_.rate_error));
    const double a = params_.accel_deg_s2;
    double t_acc = v / a;
    double t_cruise = 0.0;
    double v_peak = v;
    if (distance >= v * v / a) {
        t_cruise = (distance - v * v / a) / v;
    } else {
        // Triangular profile: never reaches the commanded rate.
        v_peak = std::sqrt(distance * a);
        t_acc = v_peak / a;
    }
    double tc = t;
    double th = theta0;
    const Segment up{tc, tc + t_acc, th, 0.0, sign * a};
    plan_.push_back(up);
    tc = up.t1;
    th = up.theta_at(up.t1);
    if (t_cruise > 0.0) {
        const Segment cruise{tc, tc + t_cruise, th, sign * v_peak, 0.0};
        plan_.push_back(cruise);
        tc = cruise.t1;
        th = cruise.theta_at(cruise.t1);
    }
    // The braking segment is anchored on the target so the table ends exactly there.
    const double braking = 0.5 * v_peak * t_acc;
    plan_.push_back(
        Segment{tc, tc + t_acc, true_target - sign * braking, sign * v_peak, -sign * a});
    rest_theta_ = true_target;
    spinning_ = false;
    move_t0_ = t;
    move_t1_ = tc + t_acc;
}

Result<void> TurntableModel::move_to(double t, double target_deg, double rate_deg_s) {
    if (!std::isfinite(target_deg)) {
        return make_error(Errc::invalid_argument, "target is not a finite angle");
    }
    if (auto ok = check_move_rate(rate_deg_s); !ok) {
        return ok;
    }
    if (auto ok = check_can_move(t); !ok) {
        return ok;
    }
    const double current = position(t);
    delta_prev_ = delta_at(t);
    delta_next_ =
        rng_.symmetric(Stream::positioning, moves_, params_.positioning_error_arcsec) * kArcsec;
    double true_target = zero_offset_ + target_deg + delta_next_;
    if (short_by_arcsec_) {
        const double sign = target_deg >= current ? 1.0 : -1.0;
        true_target -= sign * *short_by_arcsec_ * kArcsec;
        short_by_arcsec_.reset();
    }
    target_ = target_deg;
    positioned_ = true;  // in position once the move has run to its end
    plan_move(t, true_target, rate_deg_s);
    ++moves_;
    return {};
}

Result<void> TurntableModel::move_by(double t, double delta_deg, double rate_deg_s) {
    if (!std::isfinite(delta_deg)) {
        return make_error(Errc::invalid_argument, "increment is not a finite angle");
    }
    if (auto ok = check_move_rate(rate_deg_s); !ok) {
        return ok;
    }
    if (auto ok = check_can_move(t); !ok) {
        return ok;
    }
    // Relative to the last target, so that repeated steps do not accumulate positioning error
    // (a move that landed short is corrected by the next); from where the table rests when a
    // stop, a spin, an e-stop or a fault cut the last move short.
    const double base = positioned_ ? target_ : position(t);
    return move_to(t, base + delta_deg, rate_deg_s);
}

Result<void> TurntableModel::spin(double t, double rate_deg_s) {
    if (!std::isfinite(rate_deg_s) || std::abs(rate_deg_s) > params_.max_rate_deg_s) {
        return make_error(Errc::invalid_argument, "spin rate outside the table's limits");
    }
    if (auto ok = check_remote(); !ok) {
        return ok;
    }
    const TurntableStatus s = status(t);
    if (s.estop || s.fault || stalled_) {
        return make_error(Errc::fault, "table faulted: clear the fault first");
    }
    if (s.pointing_busy) {
        return make_error(Errc::invalid_state, "axis is being re-pointed");
    }
    if (t < motion_end() && !spinning_) {
        return make_error(Errc::invalid_state, "table is executing a move: stop it first");
    }
    if (rate_deg_s != 0.0) {
        positioned_ = false;  // a spin ends position control; spin 0 at rest changes nothing
    }
    plan_ramp(t, rate_deg_s, params_.accel_deg_s2);
    move_t0_ = move_t1_ = t;
    return {};
}

Result<void> TurntableModel::stop(double t) {
    // Accepted under the local panel too: the host can always stop the table (docs/protocols.md).
    if (t < motion_end()) {
        plan_ramp(t, 0.0, params_.accel_deg_s2);
        move_t1_ = std::min(move_t1_, t);
        positioned_ = false;  // the move, if one ran, was cut short
    }
    return {};
}

void TurntableModel::emergency_stop(double t) {
    estop_latched_ = true;
    if (t < motion_end()) {
        plan_ramp(t, 0.0, params_.estop_decel_deg_s2);
        move_t1_ = std::min(move_t1_, t);
        positioned_ = false;
    }
}

Result<void> TurntableModel::clear_fault(double t) {
    if (auto ok = check_remote(); !ok) {
        return ok;
    }
    if (estop_button_) {
        return make_error(Errc::fault, "emergency stop button still pressed");
    }
    if (t < motion_end()) {
        return make_error(Errc::invalid_state, "table still braking");
    }
    estop_latched_ = false;
    drive_fault_ = false;
    stalled_ = false;
    return {};
}

Result<void> TurntableModel::zero(double t) {
    if (auto ok = check_remote(); !ok) {
        return ok;
    }
    const TurntableStatus s = status(t);
    if (s.moving) {
        return make_error(Errc::invalid_state, "cannot zero while moving");
    }
    if (s.fault) {
        return make_error(Errc::fault, "cannot zero a faulted table");
    }
    // The table is where its target is: position, target_deg 0, in position.
    zero_offset_ = true_angle(t) - delta_at(t);
    target_ = 0.0;
    positioned_ = true;
    return {};
}

Result<void> TurntableModel::set_pointing(double t, Pointing p) {
    if (!params_.motorised_pointing) {
        return make_error(Errc::not_supported, "this table cannot point its own axis");
    }
    if (auto ok = check_remote(); !ok) {
        return ok;
    }
    const TurntableStatus s = status(t);
    if (s.fault) {
        return make_error(Errc::fault, "table faulted: clear the fault first");
    }
    if (s.moving || s.pointing_busy) {
        return make_error(Errc::invalid_state, "table is busy");
    }
    pointing_ = pointing(t);
    pointing_next_ = p;
    pointing_done_ = p == pointing_ ? t : t + params_.pointing_time_s;
    return {};
}

void TurntableModel::inject_stall(double t) {
    positioned_ = positioned_ && t >= motion_end();  // a move it stalls in never ends
    halt(t);
    stalled_ = true;
    stall_t_ = t;
}

void TurntableModel::inject_drive_fault(double t) {
    positioned_ = positioned_ && t >= motion_end();
    halt(t);
    drive_fault_ = true;
}

void TurntableModel::inject_short_of_position(double arcsec) {
    short_by_arcsec_ = arcsec;
}

void TurntableModel::press_estop(double t) {
    estop_button_ = true;
    emergency_stop(t);
}

void TurntableModel::release_estop() {
    estop_button_ = false;
}

std::vector<TurntableModel::Segment> TurntableModel::segments(double from, double to) const {
    std::vector<Segment> out;
    double cursor = from;
    for (const auto& s : plan_) {
        if (s.t1 <= cursor || s.t0 >= to) {
            continue;
        }
        if (s.t0 > cursor) {
            out.push_back(Segment{cursor, s.t0, s.theta0, 0.0, 0.0});
            cursor = s.t0;
        }
        Segment clipped = s;
        clipped.theta0 = s.theta_at(cursor);
        clipped.omega0 = s.omega_at(cursor);
        clipped.t0 = cursor;
        clipped.t1 = std::min(s.t1, to);
        out.push_back(clipped);
        cursor = clipped.t1;
    }
    if (cursor < to) {
        out.push_back(Segment{cursor, to, true_angle(cursor), 0.0, 0.0});
    }
    return out;
}

}  // namespace gyrocal::sim
