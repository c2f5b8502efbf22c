#include "gyrocal/runner/runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <utility>

#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/metrology/earth_rate.hpp"
#include "gyrocal/runner/counter_follow.hpp"
#include "gyrocal/runner/device_lifecycle.hpp"

namespace gyrocal::runner {

namespace {

analysis::Item item_of(engine::Item i) {
    switch (i) {
        case engine::Item::K:
            return analysis::Item::K;
        case engine::Item::Bs:
            return analysis::Item::Bs;
        case engine::Item::E:
            return analysis::Item::E;
    }
    return analysis::Item::E;
}

Clock::duration to_duration(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

std::string at(const engine::Op& op) {
    return op.where.describe() + ": ";
}

Error located(const engine::Op& op, const Error& e) {
    return make_error(e.code, at(op) + e.message);
}

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

bool is_warm_up(const engine::Plan& plan, std::size_t op_index) {
    if (op_index >= plan.ops.size() ||
        !std::holds_alternative<engine::Dwell>(plan.ops[op_index].kind)) {
        return false;
    }
    const std::size_t run = plan.ops[op_index].run;
    if (run == engine::kNoRun) {
        return false;
    }
    for (std::size_t i = plan.runs[run].first_op; i < op_index; ++i) {
        if (std::holds_alternative<engine::Zero>(plan.ops[i].kind)) {
            return false;  // after the run's zero: a dwell between readings
        }
    }
    return true;
}

void Conditions::add(double temperature_c, double humidity_pct) {
    temperature_min_c = std::min(temperature_min_c.value_or(temperature_c), temperature_c);
    temperature_max_c = std::max(temperature_max_c.value_or(temperature_c), temperature_c);
    humidity_min_pct = std::min(humidity_min_pct.value_or(humidity_pct), humidity_pct);
    humidity_max_pct = std::max(humidity_max_pct.value_or(humidity_pct), humidity_pct);
}

Runner::Runner(const engine::Plan& plan, const engine::StationLimits& limits,
               drivers::StationDevices& devices, Clock& clock, RunnerOptions options)
    : plan_(plan), limits_(limits), devices_(devices), clock_(clock), options_(options) {
    // Devices made by hand (tests, tools) meet the same trigger contract as a station file's.
    drivers::wire_triggers(devices_, clock_);
}

double Runner::now_s() const {
    return seconds_between(start_, clock_.now());
}

void Runner::flag(std::string code, std::string message) {
    flags_.push_back({std::move(code), std::move(message)});
    if (current_run_ == engine::kNoRun && flag_) {
        flag_(flags_.back());
    }
}

std::optional<std::pair<double, double>> Runner::note_environment() {
    if (devices_.environment) {
        if (const auto e = devices_.environment->read()) {
            conditions_.add(e.value().temperature_c, e.value().humidity_pct);
            return std::pair{e.value().temperature_c, e.value().humidity_pct};
        }
    }
    return std::nullopt;
}

Result<void> Runner::check_interrupt() const {
    if (interrupt_ && interrupt_()) {
        return make_error(Errc::interrupted, "interrupted");
    }
    return {};
}

// How often a followed move's stream is drained: 10 samples at 100 Hz, far from any receive
// queue's limit (a Linux socket's default holds about 278 CAN frames).
constexpr auto kFollowDrain = std::chrono::milliseconds{100};

Result<void> Runner::wait_for(Clock::duration d) {
    auto slice = std::chrono::duration_cast<Clock::duration>(options_.interrupt_slice);
    if (following_) {
        slice = std::min<Clock::duration>(slice, kFollowDrain);
    }
    while (d > Clock::duration::zero()) {
        if (auto r = check_interrupt(); !r) {
            return r;
        }
        const auto step = std::min(d, slice);
        clock_.sleep_for(step);
        d -= step;
        if (waiting_op_) {
            report_progress(*waiting_op_, seconds_between(waiting_since_, clock_.now()), false);
        }
        if (following_) {
            auto taken = devices_.gyro->take_samples();
            if (!taken) {
                return taken.error();
            }
            followed_.insert(followed_.end(), taken.value().begin(), taken.value().end());
        }
    }
    return {};
}

Result<void> Runner::wait_until(Clock::time_point t) {
    const auto now = clock_.now();
    return t > now ? wait_for(t - now) : Result<void>{};
}

Result<void> Runner::begin_run(const engine::Run& run) {
    current_run_ = run.index;
    run_flags_begin_ = flags_.size();
    if (run_start_) {
        if (auto r = run_start_(run); !r) {
            return r;
        }
    }
    for (drivers::Device* d : devices_.all()) {
        if (auto r = d->begin_run(run.key); !r) {
            return r;
        }
    }
    return {};
}

Result<void> Runner::end_run(const engine::Run& run) {
    const std::span<const analysis::Flag> flags{flags_.data() + run_flags_begin_,
                                                flags_.size() - run_flags_begin_};
    current_run_ = engine::kNoRun;
    for (drivers::Device* d : devices_.all()) {
        if (auto r = d->end_run(run.key); !r) {
            return r;
        }
    }
    if (run_end_) {
        return run_end_(run, flags);
    }
    return {};
}

Result<void> Runner::run(StartAt from) {
    if (!devices_.turntable || !devices_.gyro) {
        return make_error(Errc::invalid_state, "the station needs a turntable and a gyro");
    }
    // A runner after a pause, a fault or a suspension takes over the last one's devices, and
    // that one's stop may still be braking the table.
    const bool table_was_active = devices_.turntable->state() == drivers::DeviceState::active;
    known_position_deg_.reset();  // a pause's stop, or an operator, may have moved it
    // One lifecycle (device_lifecycle.hpp): a device the last runner left active is kept.
    if (const auto failed = bring_up(devices_.all(), LifecyclePolicy{}, &clock_)) {
        return failed->error();
    }
    if (from.run > plan_.runs.size() || (from.run > 0 && from.run == plan_.runs.size())) {
        return make_error(Errc::invalid_state, "no run " + std::to_string(from.run + 1) +
                                                   " in a plan of " +
                                                   std::to_string(plan_.runs.size()));
    }
    durations_ = engine::op_durations_s(plan_, limits_);
    total_s_ = std::accumulate(durations_.begin(), durations_.end(), 0.0);
    std::size_t first_op = 0;
    if (from.run > 0) {
        // Resume: the axis as run r − 1 left it, the laboratory's clock where it was, then
        // the ops between the runs (engine/plan.hpp).
        const engine::Run& previous = plan_.runs[from.run - 1];
        first_op = previous.end_op;
        // Only where the plan changed the pointing before: a plan that never re-points needs
        // no fix-up, and so no operator at a table that cannot report its pointing.
        const bool repointed = std::any_of(
            plan_.ops.begin(), plan_.ops.begin() + static_cast<std::ptrdiff_t>(first_op),
            [](const engine::Op& op) {
                return std::holds_alternative<engine::SetPointing>(op.kind);
            });
        engine::Op fixup{engine::SetPointing{previous.pointing, limits_.motorised_pointing},
                         plan_.runs[from.run].where, engine::kNoRun};
        if (repointed) {
            if (auto r = set_pointing(std::get<engine::SetPointing>(fixup.kind), fixup); !r) {
                (void)devices_.turntable->stop();
                return r;
            }
        }
        if (from.station_time && clock_.is_virtual()) {
            static_cast<VirtualClock&>(clock_).advance_to(*from.station_time);
        }
    }
    if (table_was_active) {
        if (auto r = wait_at_rest(); !r) {
            return r;
        }
    }
    start_ = clock_.now();
    run_zero_ = start_;
    done_s_ = std::accumulate(durations_.begin(),
                              durations_.begin() + static_cast<std::ptrdiff_t>(first_op), 0.0);
    taken_ = 0;
    for (std::size_t i = first_op; i < plan_.ops.size(); ++i) {
        const engine::Op& op = plan_.ops[i];
        const bool starts_run = op.run != engine::kNoRun && plan_.runs[op.run].first_op == i;
        const bool ends_run = op.run != engine::kNoRun && plan_.runs[op.run].end_op == i + 1;
        auto r = check_interrupt();
        if (r && starts_run) {
            r = begin_run(plan_.runs[op.run]);
        }
        if (r) {
            if (std::holds_alternative<engine::Dwell>(op.kind) ||
                std::holds_alternative<engine::Settle>(op.kind)) {
                waiting_op_ = i;
                waiting_since_ = clock_.now();
            }
            report_progress(i, 0.0, false);  // the step shown is the op under way
            if (is_warm_up(plan_, i) && warm_up_ &&
                !warm_up_(op, std::get<engine::Dwell>(op.kind).duration_s)) {
                r = Result<void>{};  // skipped: the instrument stayed warm (issue 24.1)
            } else {
                const auto* next_zero = i + 1 < plan_.ops.size()
                                            ? std::get_if<engine::Zero>(&plan_.ops[i + 1].kind)
                                            : nullptr;
                next_is_table_zero_ = next_zero != nullptr && next_zero->turntable;
                r = execute(op);
            }
            waiting_op_.reset();
        }
        if (r && ends_run) {
            r = end_run(plan_.runs[op.run]);
        }
        if (!r) {
            // Any fault stops the table (a controlled stop; the device may be gone already).
            (void)devices_.turntable->stop();
            return r;
        }
        if (std::holds_alternative<engine::Sample>(op.kind)) {
            ++taken_;
        }
        done_s_ += durations_[i];
        report_progress(i, 0.0, true);
    }
    return {};
}

void Runner::report_progress(std::size_t i, double into_s, bool done) {
    if (!progress_) {
        return;
    }
    const engine::Op& op = plan_.ops[i];
    // Within an op, never beyond its estimate: a move running long does not run the percent
    // past the next op's start.
    const double into = done ? 0.0 : std::clamp(into_s, 0.0, durations_[i]);
    Progress p;
    p.op = done ? i + 1 : i;
    p.ops = plan_.ops.size();
    p.run = op.run;
    p.runs = plan_.runs.size();
    p.readings = taken_;
    p.readings_total = plan_.readings;
    p.elapsed_s = now_s();
    p.eta_s = std::max(0.0, total_s_ - done_s_ - into);
    p.percent = total_s_ > 0.0 ? 100.0 * (done_s_ + into) / total_s_ : 100.0;
    p.step = engine::describe(op);
    if (!done && waiting_op_ == i) {
        // "warm-up dwell 3600 s, 42 min left" (issue 24.3).
        const double left = std::max(0.0, durations_[i] - into);
        char buf[48];
        if (left >= 120.0) {
            std::snprintf(buf, sizeof buf, ", %.0f min left", std::floor(left / 60.0));
        } else {
            std::snprintf(buf, sizeof buf, ", %.0f s left", std::ceil(left));
        }
        p.step = (is_warm_up(plan_, i) ? "warm-up " : "") + p.step + buf;
    }
    progress_(p);
}

Result<void> Runner::execute(const engine::Op& op) {
    const std::optional<Clock::time_point> at_rest = std::exchange(seen_at_rest_, std::nullopt);
    // Only moves, zeros and the waits and readings between them leave the table where the
    // runner knows it; anything else (a prompt, a re-pointing) makes the next move read it.
    if (!std::holds_alternative<engine::MoveTo>(op.kind) &&
        !std::holds_alternative<engine::MoveBy>(op.kind) &&
        !std::holds_alternative<engine::Zero>(op.kind) &&
        !std::holds_alternative<engine::Settle>(op.kind) &&
        !std::holds_alternative<engine::Dwell>(op.kind) &&
        !std::holds_alternative<engine::Sample>(op.kind)) {
        known_position_deg_.reset();
    }
    return std::visit(
        [&](const auto& k) -> Result<void> {
            using T = std::decay_t<decltype(k)>;
            if constexpr (std::is_same_v<T, engine::MoveTo>) {
                return move(k.angle_deg, k.rate_deg_s, k.max_time_s, false, op);
            } else if constexpr (std::is_same_v<T, engine::MoveBy>) {
                return move(k.delta_deg, k.rate_deg_s, k.max_time_s, true, op);
            } else if constexpr (std::is_same_v<T, engine::Zero>) {
                // A zero is the reference of the readings after it: not in a bounce either.
                if (!held_) {
                    if (auto h = hold_in_position(op); !h) {
                        return h;
                    }
                }
                if (auto r = zero(k); !r) {
                    return located(op, r.error());
                }
                return {};
            } else if constexpr (std::is_same_v<T, engine::Settle> ||
                                 std::is_same_v<T, engine::Dwell>) {
                // A wait after a move spends its tail on the in-position hold (issue 24.4).
                return settle(k.duration_s, at_rest, op);
            } else if constexpr (std::is_same_v<T, engine::Sample>) {
                return sample(k, op);
            } else if constexpr (std::is_same_v<T, engine::SetPointing>) {
                return set_pointing(k, op);
            } else if constexpr (std::is_same_v<T, engine::EarthRateCompensation>) {
                return compensate_earth_rate(k, op);
            } else if constexpr (std::is_same_v<T, engine::StaticRecord>) {
                return static_record(k, op);
            } else if constexpr (std::is_same_v<T, engine::Prompt>) {
                if (!prompt_ || !prompt_(k.text)) {
                    return make_error(Errc::invalid_state,
                                      at(op) + "the operator did not confirm: " + k.text);
                }
                return {};
            } else {
                return check_environment(k, op);
            }
        },
        op.kind);
}

// An immediate pause stops the table with its deceleration, and an operator may resume before
// it is still: a move commanded then is refused ("table is moving") and the session faults.
// So a resumed runner first waits, on its own clock, for the table to stand still.
Result<void> Runner::wait_at_rest() {
    constexpr Seconds kBrakeBound{120.0};  // far beyond any table's deceleration from its top rate
    const auto deadline = clock_.now() + std::chrono::duration_cast<Clock::duration>(kBrakeBound);
    const auto poll = std::chrono::duration_cast<Clock::duration>(options_.status_poll);
    while (true) {
        const auto s = devices_.turntable->status();
        if (!s) {
            return make_error(s.error().code, "before resuming: " + s.error().message);
        }
        if (!s.value().moving) {
            return {};
        }
        if (clock_.now() >= deadline) {
            return make_error(Errc::timeout,
                              "before resuming: the table did not stand still "
                              "within 120 s of its stop");
        }
        if (auto w = wait_for(poll); !w) {
            return w;
        }
    }
}

Result<void> Runner::wait_in_position(Clock::time_point arrival, Seconds timeout,
                                      const engine::Op& op) {
    const auto deadline = arrival + std::chrono::duration_cast<Clock::duration>(timeout);
    const auto watch = std::chrono::duration_cast<Clock::duration>(options_.motion_watch);
    const auto poll = std::chrono::duration_cast<Clock::duration>(options_.status_poll);
    while (true) {
        const auto sent = clock_.now();
        const auto s = devices_.turntable->status();
        if (!s) {
            return located(op, s.error());
        }
        if (s.value().fault || s.value().estop) {
            return make_error(Errc::fault, at(op) + "the table reports a fault (code " +
                                               std::to_string(s.value().fault_code) + ")");
        }
        if (s.value().in_position && !s.value().moving && !s.value().pointing_busy) {
            // When the table was seen at rest: half the read's round trip after it went out
            // (a settle after the move counts from there: issue 24.4, a 150 ms gateway).
            seen_at_rest_ = sent + (clock_.now() - sent) / 2;
            return {};
        }
        const auto now = clock_.now();
        if (now >= deadline) {
            return make_error(Errc::timeout, at(op) + "the table did not reach its position");
        }
        // On its way: the next look is one watch interval on, or at the arrival when that is
        // less than two intervals away — a look just before the arrival would cost a whole
        // round trip on a slow link (150 ms behind a gateway) only to find the table still
        // moving. On the real clock it goes out at the arrival plus 10 ms, so that the read
        // meets the controller (half its round trip on) after the table's stop: the
        // controller started the move half the command's round trip after `arrival`'s origin.
        Clock::duration wait = poll;
        if (now < arrival) {
            const auto left = arrival - now;
            wait = std::min(watch, left);
            if (!clock_.is_virtual() && left < 2 * watch) {
                wait = left + std::chrono::milliseconds{10};  // virtual reads cost nothing
            }
        }
        if (auto w = wait_for(wait); !w) {
            return w;
        }
    }
}

// A counter of `bits` bits is unwrapped right only if successive samples differ by less than
// half its range, 2^(bits−1) counts (protocol/counter_unwrapper.hpp). A move of d degrees at
// v °/s turns it by K·d counts at K·v counts/s: when K·d reaches a quarter of the range the
// runner streams through the move at f = 4·K·v/2^(bits−1) Hz, so consecutive samples are a
// quarter of that half apart (issue 16.2). 16 bits at 2768 counts/°: from 5.9° on; 20.3 Hz at
// 60 °/s, 101.4 Hz at 300 °/s.
Result<double> Runner::counter_follow_rate(double distance_deg, double rate_deg_s,
                                           const engine::Op& op) const {
    const int bits = devices_.gyro->counter_bits();
    const double half = std::ldexp(1.0, bits - 1);
    const auto& k = limits_.gyro_counts_per_deg;
    if (!k) {
        if (bits < 32) {
            return make_error(Errc::invalid_state,
                              at(op) + "the gyro's " + std::to_string(bits) +
                                  "-bit counter can wrap unseen during a move: the station file "
                                  "must give gyro.counts_per_deg for the runner to follow it");
        }
        return 0.0;  // a 32-bit counter: 2^31 counts is 776,000° at 2768 counts/°
    }
    if (*k * distance_deg < half / 4.0) {
        return 0.0;
    }
    return std::max(10.0, std::ceil(4.0 * *k * rate_deg_s / half));
}

// After a followed move: a gap between streamed samples, by their count ((lost + 1)/f) or by
// their own times (a stall), in which the counter could turn by half its range or more means
// it could have wrapped unseen, and the run stops rather than take a wrong count (issue 16.2;
// counter_follow.hpp).
Result<void> Runner::check_counter_followed(double distance_deg, double rate_deg_s, double rate_hz,
                                            const engine::Op& op) {
    following_ = false;
    const auto stopped = devices_.gyro->stop_stream();
    auto samples = devices_.gyro->take_samples();
    if (!stopped) {
        return located(op, stopped.error());
    }
    if (!samples) {
        return located(op, samples.error());
    }
    samples.value().insert(samples.value().begin(), followed_.begin(), followed_.end());
    followed_.clear();
    const int bits = devices_.gyro->counter_bits();
    const double half = std::ldexp(1.0, bits - 1);
    const double k = *limits_.gyro_counts_per_deg;
    // 5 % above the commanded rate: the table's own rate error and overshoot.
    const double counts_per_s = k * rate_deg_s * 1.05;
    const std::string what = at(op) + "the gyro's " + std::to_string(bits) + "-bit counter ";
    if (samples.value().empty()) {
        return make_error(Errc::protocol, what + "was not sampled during a move of " +
                                              num(distance_deg) +
                                              "°: it could have wrapped unseen (no stream "
                                              "sample at " +
                                              num(rate_hz) + " Hz arrived)");
    }
    if (auto why = unseen_wrap(samples.value(), rate_hz, counts_per_s, half)) {
        return make_error(Errc::protocol, what + "could have wrapped unseen: " + *why);
    }
    return {};
}

Result<void> Runner::move(double target_deg, double rate_deg_s, std::optional<double> max_time_s,
                          bool relative, const engine::Op& op) {
    // Where the table is: where the last move brought it in position (or 0 after its zero)
    // when nothing has moved it since, else read. A relative move needs neither. Behind a
    // 150 ms gateway a read saved is 150 ms a move (issue 24.4).
    // On the virtual clock a read costs no station time and is always made: a resumed runner,
    // which must read, then moves exactly as an uninterrupted one (the same certificate).
    std::optional<double> from =
        relative || clock_.is_virtual() ? std::nullopt : known_position_deg_;
    known_position_deg_.reset();
    if (!relative && !from) {
        const auto before = devices_.turntable->position();
        if (!before) {
            return located(op, before.error());
        }
        from = before.value().angle.deg();
    }
    const double distance = relative ? std::abs(target_deg) : std::abs(target_deg - *from);
    if (distance <= kSameAngleDeg && !clock_.is_virtual()) {
        // Already there: nothing is sent, so the move costs no round trip the plan (0 s for no
        // distance) does not count; the hold before the next zero or reading still checks
        // the in-position flag. (On the virtual clock a command costs no station time: it is
        // sent as before, so virtual-time sessions keep their timing and their certificates.)
        known_position_deg_ = relative ? std::nullopt : from;
        return {};
    }
    held_ = false;  // a move can bounce at its end: the next reading waits for the hold
    held_since_.reset();
    const std::uint64_t reopened_before = link_reopenings();
    const double predicted = engine::move_time_s(distance, rate_deg_s, limits_.accel_deg_s2);
    const auto t0 = clock_.now();
    const auto target = Angle::degrees(target_deg);
    const auto rate = AngularRate::deg_per_s(rate_deg_s);
    const auto follow = counter_follow_rate(distance, rate_deg_s, op);
    if (!follow) {
        return follow.error();
    }
    if (follow.value() > 0.0) {
        if (auto st = devices_.gyro->start_stream(follow.value()); !st) {
            return located(op, st.error());
        }
        following_ = true;
        followed_.clear();
    }
    auto r = relative ? devices_.turntable->move_by(target, rate)
                      : devices_.turntable->move_to(target, rate);
    if (!r) {
        following_ = false;
        followed_.clear();
        return located(op, r.error());
    }
    const auto arrival = t0 + to_duration(predicted);
    auto w = wait_in_position(arrival, options_.move_timeout_margin, op);
    if (follow.value() > 0.0) {
        if (auto c = check_counter_followed(distance, rate_deg_s, follow.value(), op); !c && w) {
            return c;
        }
    }
    if (!w) {
        return w;
    }
    // The first in-position read: the hold's chain starts there (in_position.cpp).
    held_since_ = clock_.now();
    last_hold_read_ = clock_.now();
    if (!relative) {
        known_position_deg_ = target_deg;  // in position: within its window of the target
    }
    if (const auto reopened = link_reopenings() - reopened_before; reopened > 0) {
        flag("link_reopened", at(op) + "a device link hung up and was reopened " +
                                  std::to_string(reopened) +
                                  " time(s) during the move; the driver read the table's target "
                                  "back before it went on (its device log says what it found)");
    }
    // The rotation time of clause 7.1/7.4: from the command to the stop (as the station saw
    // it, to within one status poll).
    const double rotation = seconds_between(t0, clock_.now());
    if (max_time_s && rotation > *max_time_s + options_.status_poll.count()) {
        flag("rotation_time", at(op) + "the move took " + num(rotation) +
                                  " s, beyond the bound of " + num(*max_time_s) + " s");
    }
    return {};
}

Result<void> Runner::zero(const engine::Zero& z) {
    // "Zero both": the two at one instant of station time (no wait in between).
    if (z.turntable) {
        known_position_deg_.reset();
        if (auto r = devices_.turntable->zero(); !r) {
            return r;
        }
        known_position_deg_ = 0.0;  // the zero is where the table stands
    }
    if (z.gyro) {
        if (auto r = devices_.gyro->zero(); !r) {
            return r;
        }
    }
    run_zero_ = clock_.now();
    return {};
}

Result<Runner::Latched> Runner::latch_one(const engine::Op& op, ReadingNotes& notes,
                                          bool defer_table) {
    const drivers::LatchMode mode = devices_.turntable->latch_mode();
    drivers::PositionLatch* latch = devices_.turntable->position_latch();
    for (int attempt = 0;; ++attempt) {
        const auto event = devices_.trigger->fire();
        if (!event) {
            // A trigger lost on its way (a hang-up before it went out) is retried the same way.
            if (event.error().code == Errc::timeout && attempt < options_.latch_retries) {
                ++notes.retried;
                notes.retry_reason = event.error().message;
                continue;
            }
            return located(op, event.error());
        }
        const std::uint32_t id = event.value().id;
        // Unlatched, the table is read at the trigger instant, before the gyro's sample is
        // waited for; the reading carries the measured skew (docs/devices.md "Trigger contract").
        std::optional<drivers::TablePosition> table;
        if (mode == drivers::LatchMode::none || latch == nullptr) {
            auto p = devices_.turntable->position();
            if (!p) {
                return located(op, p.error());
            }
            table = p.value();
        }
        auto g = devices_.gyro->read_latched(id, options_.latch_timeout);
        if (!g) {
            // A lost or damaged latched sample (a dropped frame, a bad CRC, mismatched halves)
            // is retried with a new trigger, a bounded number of times (issue 16.1).
            if (g.error().code == Errc::timeout && attempt < options_.latch_retries) {
                ++notes.retried;
                notes.retry_reason = g.error().message;
                continue;
            }
            if (g.error().code == Errc::timeout) {
                return located(
                    op, make_error(Errc::timeout, g.error().message + " (the sample was lost at " +
                                                      std::to_string(attempt + 1) + " triggers)"));
            }
            return located(op, g.error());
        }
        const drivers::GyroSample& sample = g.value();
        // The driver decoded its wire's status (GyroSample::status): no DAQ's bits here.
        if (sample.status.fault) {
            return located(op, make_error(Errc::fault, devices_.gyro->name() +
                                                           ": the instrument reports a fault at "
                                                           "trigger " +
                                                           std::to_string(id)));
        }
        notes.warmup = notes.warmup || sample.status.warmup;
        if (sample.lost_unknown()) {
            notes.lost_unknown = true;  // the link was reopened: how many is not known
        } else {
            notes.frames_lost += sample.lost_before;
        }
        if (defer_table) {
            // The latch FIFO holds it: read with the window's others at its end (sample()).
            return Latched{sample, 0.0, id, std::nullopt, true};
        }
        if (!table) {
            auto p = latch->latched_position(id);
            if (!p && p.error().code == Errc::fault) {
                return located(op, p.error());
            }
            if (p) {
                table = p.value();
            } else {
                // Asked for and not latched: read now, flagged with its skew, never a wait.
                auto now = devices_.turntable->position();
                if (!now) {
                    return located(op, now.error());
                }
                table = now.value();
                notes.unlatched_reason = p.error().message;
            }
        }
        if (table->in_position && !*table->in_position) {
            // The latch's own status read shows the table out of position (a bounce): that
            // trigger is taken again once the flag has held (issue 24.4).
            if (attempt < options_.latch_retries) {
                ++notes.retried;
                ++notes.out_of_position;
                notes.retry_reason = "the table's status at the latch of trigger " +
                                     std::to_string(id) + " showed it out of position";
                held_ = false;
                held_since_.reset();
                if (auto h = hold_in_position(op); !h) {
                    return h.error();
                }
                continue;
            }
            notes.not_in_position = true;
        }
        if (!table->trigger) {
            ++notes.unlatched;
            notes.max_skew_s =
                std::max(notes.max_skew_s, std::abs(seconds_between(event.value().t, table->t)));
        }
        return Latched{sample, table->angle.deg(), id, table->in_position, false};
    }
}

std::vector<std::string> Runner::flag_reading(const engine::Sample& s, const engine::Op& op,
                                              const ReadingNotes& notes) {
    std::vector<std::string> codes;
    const std::string reading = at(op) + "reading " + std::to_string(s.reading + 1) + ": ";
    if (notes.retried > 0) {
        codes.emplace_back("sample_retried");
        flag("sample_retried", reading + std::to_string(notes.retried) +
                                   " latched sample(s) lost and retried with a new trigger (" +
                                   notes.retry_reason + ")");
    }
    if (notes.lost_unknown) {
        codes.emplace_back("frames_lost");
        flag("frames_lost",
             reading +
                 "gyro frames lost in the DAQ's sequence during the reading, how "
                 "many unknown: the DAQ's link was reopened" +
                 (notes.frames_lost > 0 ? " (and " + std::to_string(notes.frames_lost) + " more)"
                                        : std::string{}));
    } else if (notes.frames_lost > 0) {
        codes.emplace_back("frames_lost");
        flag("frames_lost", reading + std::to_string(notes.frames_lost) +
                                " gyro frame(s) lost in the DAQ's sequence during the reading");
    }
    if (notes.warmup) {
        codes.emplace_back("gyro_warmup");
        flag("gyro_warmup", reading + "the instrument reported warm-up");
    }
    if (notes.unlatched > 0) {
        std::string why = devices_.turntable->latch_mode() == drivers::LatchMode::none
                              ? "the table has no latch (latch: none)"
                              : notes.unlatched_reason;
        codes.emplace_back("table_unlatched");
        flag("table_unlatched", reading + "the table's position was read, not latched, at " +
                                    std::to_string(notes.unlatched) + " trigger(s), up to " +
                                    num(notes.max_skew_s * 1e3) + " ms from the trigger (" + why +
                                    ")");
    }
    if (notes.not_in_position) {
        codes.emplace_back("table_not_in_position");
        flag("table_not_in_position",
             reading + "the table did not report in position after the reading");
    }
    return codes;
}

Result<void> Runner::sample(const engine::Sample& s, const engine::Op& op) {
    const auto n = static_cast<std::size_t>(
        std::max(1.0, std::round(s.average_s * options_.samples_per_second)));
    const double spacing = s.average_s / static_cast<double>(n);
    double gyro_sum = 0.0;
    double table_sum = 0.0;
    double counts_sum = 0.0;
    double t_sum = 0.0;
    std::uint32_t first_trigger = 0;
    ReadingNotes notes;
    // Trigger k fires at the window's start + k spacings: a latch's own round trips (a trigger,
    // a latch request and its read-back, about 1 ms on the real clock) do not push the next
    // one later, so the window is the n spacings the dry run counts, not n × (spacing +
    // latch). A latch that overran its slot (a lost sample retried after latch_timeout) moves
    // the rest of the window on: the next trigger comes one spacing after it.
    if (!held_) {
        if (auto h = hold_in_position(op); !h) {
            return h;
        }
    }
    const std::uint64_t reopened_before = link_reopenings();
    const auto step = to_duration(spacing);
    auto slot = clock_.now();
    const auto window_start = slot;  // the window is timed from its first trigger
    double max_latch_s = 0.0;
    // latch: hardware on a controller with a latch FIFO: the table latches at each trigger by
    // itself and the window's latches are read in one request at its end (docs/protocols.md
    // "The latch FIFO"), one round trip a window, not one a trigger.
    drivers::LatchFifo* fifo = devices_.turntable->latch_mode() == drivers::LatchMode::hardware
                                   ? devices_.turntable->latch_fifo()
                                   : nullptr;
    std::vector<Latched> slots;
    slots.reserve(n);
    for (std::size_t k = 0; k < n; ++k) {
        if (k > 0) {
            if (auto w = wait_until(slot); !w) {
                return w;
            }
        }
        const auto latch_start = clock_.now();
        const int retried_before = notes.retried;
        auto latched = latch_one(op, notes, fifo != nullptr);
        if (!latched) {
            return latched.error();
        }
        slots.push_back(latched.value());
        const std::size_t waiting = static_cast<std::size_t>(
            std::count_if(slots.begin(), slots.end(), [](const Latched& l) { return l.deferred; }));
        if (fifo != nullptr && waiting == fifo->depth() && k + 1 < n) {
            // The FIFO full before the window's end: its latches in one read now.
            if (auto r = take_from_fifo(*fifo, slots, op, notes); !r) {
                return r;
            }
        }
        max_latch_s = std::max(max_latch_s, seconds_between(latch_start, clock_.now()));
        slot += step;
        if (const auto now = clock_.now(); now > slot) {
            // A latch slower than the spacing (a 150 ms gateway's round trip) is followed by
            // the next trigger at once: the window is timed from the triggers, not padded
            // with a spacing after each late latch (issue 24.4). A retried sample still moves
            // the rest of the window on by a spacing.
            slot = notes.retried > retried_before ? now + step : now;
        }
    }
    // The window ends with its last trigger's spacing (or its late latch); the latch FIFO's
    // read-back of the window comes after it, as the status read does.
    const auto triggers_done = std::max(slot, clock_.now());
    if (fifo != nullptr) {
        if (auto r = take_from_fifo(*fifo, slots, op, notes); !r) {
            return r;
        }
    }
    first_trigger = slots.front().trigger;
    for (const Latched& l : slots) {
        gyro_sum += l.gyro.angle.deg();
        counts_sum += static_cast<double>(l.gyro.counts);
        table_sum += l.table_deg;
        t_sum += seconds_between(run_zero_, l.gyro.t);
    }
    const std::optional<bool> last_in_position = slots.back().in_position;
    // The table's state over the window: a fault or an e-stop makes the reading no reading
    // (issue 16.3); one status read a reading, unless the last latch's own reply carried the
    // status (Modbus function 23: fault bits checked, in position): a round trip saved.
    if (last_in_position && *last_in_position) {
        // in position at the window's last trigger, no fault or e-stop
    } else if (const auto st = devices_.turntable->status()) {
        if (st.value().fault || st.value().estop) {
            return make_error(
                Errc::fault,
                at(op) + "the table reports " +
                    (st.value().estop
                         ? std::string{"an e-stop"}
                         : "a fault (code " + std::to_string(st.value().fault_code) + ")") +
                    " after reading " + std::to_string(s.reading + 1));
        }
        notes.not_in_position = notes.not_in_position || !st.value().in_position;
    } else {
        return located(op, st.error());
    }
    std::vector<std::string> reading_flags = flag_reading(s, op, notes);
    // The window is n spacings long (the dry run's estimate and the procedures' timing, e.g.
    // 7.3's dwell of interval − average, count a sample as its whole averaging window): the
    // last trigger's spacing is waited out, the status read above within it, so readings
    // come at the procedure's interval.
    if (auto w = wait_until(slot); !w) {
        return w;
    }
    flag_window(
        s, op,
        seconds_between(window_start,
                        fifo != nullptr ? std::min(triggers_done, clock_.now()) : clock_.now()),
        max_latch_s, notes.retried, link_reopenings() - reopened_before);
    const double nd = static_cast<double>(n);
    analysis::RawReading r;
    r.item = item_of(s.labels.item);
    r.repeat = s.labels.repeat;
    r.rate_deg_s = s.labels.rate_deg_s;
    r.pointing = s.labels.pointing;
    r.point_deg = s.labels.point_deg;
    r.t_s = t_sum / nd;
    r.gyro_deg = gyro_sum / nd;
    if (r.item != analysis::Item::Bs) {
        r.table_deg = table_sum / nd;
    }
    if (r.item == analysis::Item::K) {
        // The mean, not rounded: ten latched counts resolve a tenth of a count (issue 11.1).
        r.gyro_counts = counts_sum / nd;
    }
    r.row = op.where;
    r.flags = std::move(reading_flags);
    if (s.max_delay_s && *r.t_s > *s.max_delay_s) {
        flag("read_delay", at(op) + "reading " + std::to_string(s.reading + 1) + " came " +
                               num(*r.t_s) + " s after its run's zero, beyond " +
                               num(*s.max_delay_s) + " s (Appendix A)");
    }
    readings_.push_back(r);
    const auto lab = note_environment();
    if (reading_) {
        ReadingRecord record{readings_.back(),
                             op.run,
                             s.reading,
                             first_trigger,
                             seconds_between(Clock::time_point{}, clock_.now()),
                             lab ? std::optional{lab->first} : std::nullopt,
                             lab ? std::optional{lab->second} : std::nullopt};
        if (auto c = reading_(record); !c) {  // committed before the runner moves on
            return located(op, c.error());
        }
    }
    return {};
}

Result<void> Runner::set_pointing(const engine::SetPointing& p, const engine::Op& op) {
    held_ = false;
    held_since_.reset();
    const auto current = devices_.turntable->pointing();
    if (current && current.value() == p.pointing) {
        return {};
    }
    drivers::AxisPointer* pointer = devices_.turntable->axis_pointer();
    if (p.motorised && pointer != nullptr) {
        if (auto r = pointer->set_pointing(p.pointing); !r) {
            return located(op, r.error());
        }
        return wait_in_position(clock_.now() + to_duration(limits_.pointing_time_s),
                                options_.move_timeout_margin, op);
    }
    const std::string text =
        "point the turntable's axis " + std::string{to_string(p.pointing)} + ", then confirm";
    if (!prompt_ || !prompt_(text)) {
        return make_error(
            Errc::not_supported,
            at(op) + "the table cannot point its own axis and nobody confirmed: " + text);
    }
    return {};
}

// Clause 7 asks for the instrument's Earth-rate compensation before calibration. It is
// recorded as a flag with code earth_rate_compensation (journalled with the run's flags, so
// a resumed session keeps it); the outputs list these apart from the flags. The record names
// the pointing, not the step: a resumed session sets the compensation again (the instrument
// may have been restarted) and its record is the same one, counted once.
Result<void> Runner::compensate_earth_rate(const engine::EarthRateCompensation& c,
                                           const engine::Op& op) {
    if (compensated_for_ == c.pointing) {
        return {};  // the compensation in force is for this pointing already
    }
    const std::string axis = "axis " + std::string{to_string(c.pointing)};
    std::string rate;
    if (limits_.latitude_deg) {
        const AngularRate w = metrology::earth_rate_along(c.pointing, *limits_.latitude_deg);
        rate = " (the Earth rate along it at latitude " + num(*limits_.latitude_deg) +
               "°: " + num(w.deg_h()) + " °/h)";
    }
    using C = engine::StationLimits::Compensation;
    switch (limits_.earth_rate_compensation) {
        case C::operator_set: {
            const std::string text = "set the instrument's Earth-rate compensation for the " +
                                     axis + rate + ", then confirm";
            if (!prompt_ || !prompt_(text)) {
                return make_error(Errc::invalid_state,
                                  at(op) + "the operator did not confirm: " + text);
            }
            flag("earth_rate_compensation", axis + ": set by the operator" + rate);
            break;
        }
        case C::automatic:
            flag("earth_rate_compensation",
                 axis +
                     ": the instrument compensates for its pointing itself "
                     "(gyro.earth_rate_compensation: automatic)" +
                     rate);
            break;
        case C::none:
            flag("earth_rate_uncompensated",
                 axis +
                     ": the instrument does not compensate the Earth rate "
                     "(gyro.earth_rate_compensation: none); clause 7 asks for it "
                     "before calibration, and Bs and Cg then hold the Earth rate" +
                     rate);
            break;
    }
    compensated_for_ = c.pointing;
    return {};
}

Result<void> Runner::check_environment(const engine::CheckEnvironment& c, const engine::Op& op) {
    if (!devices_.environment) {
        flag("environment", at(op) + "no environment sensor: clause 6.2 conditions unchecked");
        return {};
    }
    const auto e = devices_.environment->read();
    if (!e) {
        return located(op, e.error());
    }
    // Not added to conditions_: those are the laboratory's with the readings (one note each,
    // journalled with it), so a resumed session states the same conditions.
    if (c.temperature_c && (e.value().temperature_c < c.temperature_c->low ||
                            e.value().temperature_c > c.temperature_c->high)) {
        flag("environment", at(op) + "temperature " + num(e.value().temperature_c) +
                                " degC outside clause 6.2's band");
    }
    if (c.humidity_pct && (e.value().humidity_pct < c.humidity_pct->low ||
                           e.value().humidity_pct > c.humidity_pct->high)) {
        flag("environment",
             at(op) + "humidity " + num(e.value().humidity_pct) + " % outside clause 6.2's band");
    }
    return {};
}

}  // namespace gyrocal::runner
