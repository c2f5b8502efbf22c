#include "gyrocal/sim/devices/sim_devices.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "gyrocal/api/protocol/gyro_status.hpp"

namespace gyrocal::sim::devices {

namespace {

Clock::time_point station_time(SimStation& station, double t_s) {
    // SimStation's time is seconds since its own epoch, which is the clock's time at its
    // construction; map it back onto the clock.
    const double offset = t_s - station.now_s();
    return station.clock().now() +
           std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset));
}

TableStatus convert(const gyrocal::sim::TurntableStatus& s) {
    TableStatus t;
    t.ready = s.ready;
    t.moving = s.moving;
    t.in_position = s.in_position;
    t.fault = s.fault;
    t.estop = s.estop;
    t.remote = s.remote;
    t.pointing_busy = s.pointing_busy;
    t.fault_code = s.fault_code;
    return t;
}

// The error of an operation while the station says the device's link is lost.
std::optional<Error> lost_link(const SimStation& station, const drivers::Device& device) {
    if (!station.link_lost(device.kind())) {
        return std::nullopt;
    }
    return make_error(Errc::io, device.name() + ": link lost (simulated, sim.faults.link_loss)");
}

void count_failure(DeviceStats& st) {
    ++st.requests;
    ++st.errors;
}

}  // namespace

// ---------------------------------------------------------------- SimTurntable

SimTurntable::SimTurntable(std::string name, std::shared_ptr<SimStation> station,
                           std::optional<LatchMode> latch)
    : Turntable(std::move(name)), station_(std::move(station)) {
    const auto& p = station_->params().turntable;
    set_limits(drivers::TableLimits{AngularRate::deg_per_s(p.max_rate_deg_s), p.accel_deg_s2});
    set_latch_mode(
        latch.value_or(station_->coupled_trigger() ? LatchMode::hardware : LatchMode::command));
}

Result<void> SimTurntable::link() {
    if (auto e = lost_link(*station_, *this)) {
        update_stats(count_failure);
        return fail(std::move(*e));
    }
    return {};
}

Result<void> SimTurntable::do_connect() {
    return link();
}

Result<void> SimTurntable::do_activate() {
    return link();
}

Result<void> SimTurntable::do_begin_run(std::string_view run_key) {
    if (auto r = link(); !r) {
        return r;
    }
    station_->begin_run(run_key);
    return {};
}

Result<void> SimTurntable::do_end_run(std::string_view run_key) {
    // Between runs the station is also fresh (keyed on the run just ended), so whatever the
    // session does before the next run meets the same table after a resume as without one.
    return do_begin_run(std::string{run_key} + "/after");
}

template <class F>
Result<void> SimTurntable::counted(F&& f) {
    if (auto l = link(); !l) {
        return l;
    }
    Result<void> r = f();
    update_stats([&](DeviceStats& s) {
        ++s.requests;
        if (!r) {
            ++s.errors;
        }
    });
    return r;
}

Result<void> SimTurntable::do_zero() {
    return counted([&] { return station_->zero_table(); });
}
Result<void> SimTurntable::do_move_to(Angle target, AngularRate rate) {
    return counted([&] { return station_->move_to(target.deg(), rate.deg_s()); });
}
Result<void> SimTurntable::do_move_by(Angle delta, AngularRate rate) {
    return counted([&] { return station_->move_by(delta.deg(), rate.deg_s()); });
}
Result<void> SimTurntable::do_spin(AngularRate rate) {
    return counted([&] { return station_->spin(rate.deg_s()); });
}
Result<void> SimTurntable::do_stop() {
    return counted([&] { return station_->stop(); });
}
Result<void> SimTurntable::do_emergency_stop() {
    return counted([&] {
        station_->emergency_stop();
        return Result<void>{};
    });
}
Result<void> SimTurntable::do_clear_fault() {
    return counted([&] { return station_->clear_fault(); });
}
Result<void> SimTurntable::set_pointing(Pointing pointing) {
    if (auto r = require_active("set_pointing"); !r) {
        return r;
    }
    return counted([&] { return station_->set_pointing(pointing); });
}

Result<TablePosition> SimTurntable::do_position() {
    if (auto l = link(); !l) {
        return l.error();
    }
    const auto s = station_->table();
    update_stats([](DeviceStats& st) { ++st.requests; });
    return TablePosition{Angle::degrees(s.position_deg), station_time(*station_, s.t),
                         std::nullopt};
}

Result<TableStatus> SimTurntable::do_status() {
    if (auto l = link(); !l) {
        return l.error();
    }
    update_stats([](DeviceStats& st) { ++st.requests; });
    return convert(station_->table().status);
}

Result<Pointing> SimTurntable::do_pointing() {
    if (auto l = link(); !l) {
        return l.error();
    }
    return station_->table().pointing;
}

Result<void> SimTurntable::request_latch(std::uint32_t trigger) {
    if (auto l = link(); !l) {
        return l;
    }
    update_stats([](DeviceStats& st) { ++st.requests; });
    station_->latch_table(trigger);
    return {};
}

Result<TablePosition> SimTurntable::latched_position(std::uint32_t trigger) {
    if (auto l = link(); !l) {
        return l.error();
    }
    const auto latch = station_->table_latch();
    if (!latch || latch->trigger_id != trigger) {
        return make_error(Errc::invalid_state,
                          name() + ": no position latched at trigger " + std::to_string(trigger));
    }
    return TablePosition{Angle::degrees(latch->position_deg), station_time(*station_, latch->t),
                         trigger};
}

// ---------------------------------------------------------------- SimGyroDaq

SimGyroDaq::SimGyroDaq(std::string name, std::shared_ptr<SimStation> station, Seconds poll_interval)
    : GyroDaq(std::move(name)),
      station_(std::move(station)),
      poll_interval_(poll_interval),
      unwrapper_(station_->params().gyro.counter_bits) {
    set_counter_bits(station_->params().gyro.counter_bits);
}

Result<void> SimGyroDaq::link() {
    if (auto e = lost_link(*station_, *this)) {
        update_stats(count_failure);
        return fail(std::move(*e));
    }
    return {};
}

Result<void> SimGyroDaq::do_connect() {
    if (auto l = link(); !l) {
        return l;
    }
    if (port_ < 0) {
        port_ = station_->open_daq_port();
    }
    return {};
}

Result<void> SimGyroDaq::do_activate() {
    return link();
}

Result<void> SimGyroDaq::do_end_run(std::string_view run_key) {
    return do_begin_run(run_key);
}

Result<void> SimGyroDaq::do_begin_run(std::string_view /*run_key*/) {
    if (auto l = link(); !l) {
        return l;
    }
    if (station_->params().run_scoped) {
        // The instrument is powered up afresh (the turntable's begin_run restarts it): what
        // this DAQ holds from before is meaningless, and its counter starts over.
        ingest();
        streamed_.clear();
        latched_.clear();
        unwrapper_.reset();
        baseline_ = 0;
    }
    return {};
}

std::optional<GyroSample> SimGyroDaq::convert(const gyrocal::sim::GyroSample& s) {
    const auto outcome = sequencer_.next(static_cast<std::uint32_t>(s.sequence));
    update_stats([&](DeviceStats& st) { protocol::count_in(st, outcome); });
    if (outcome.verdict != protocol::SequenceVerdict::accepted) {
        return std::nullopt;
    }
    GyroSample g;
    g.lost_before = protocol::add_lost(outcome.lost_before, lost_carry_);
    lost_carry_ = 0;
    g.sequence = outcome.sequence;
    g.counts = unwrapper_.unwrap(s.reading.counter) - baseline_;
    g.angle = Angle::degrees(s.reading.angle_deg);
    g.t = station_time(*station_, s.reading.t);
    if (s.latched) {
        g.trigger = s.trigger_id;
    }
    g.status = protocol::decode_gyro_status(s.status);  // the instrument's own bits
    return g;
}

void SimGyroDaq::ingest() {
    for (const auto& s : station_->daq_drain(port_)) {
        auto g = convert(s);
        if (!g) {
            continue;
        }
        if (g->trigger) {
            latched_.push_back(*g);
        } else if (const std::size_t dropped = streamed_.push(*g); dropped > 0) {
            update_stats([&](DeviceStats& st) { st.frames_lost += dropped; });
        }
    }
}

Result<void> SimGyroDaq::do_zero() {
    if (auto l = link(); !l) {
        return l;
    }
    ingest();  // samples before the zero keep their own baseline
    station_->daq_zero();
    const auto r = station_->daq_read(port_);
    // The baseline sample is the caller's never: its place in the sequence is taken, and what
    // was lost before it is said by the next sample.
    const auto outcome = sequencer_.next(static_cast<std::uint32_t>(r.sequence));
    update_stats([&](DeviceStats& st) { protocol::count_in(st, outcome); });
    lost_carry_ = protocol::add_lost(lost_carry_, outcome.lost_before);
    baseline_ = unwrapper_.unwrap(r.reading.counter);
    update_stats([](DeviceStats& st) { ++st.requests; });
    return {};
}

Result<GyroSample> SimGyroDaq::do_read_latched(std::uint32_t trigger, Seconds timeout) {
    Clock& clock = station_->clock();
    const auto deadline = clock.now() + std::chrono::duration_cast<Clock::duration>(timeout);
    while (true) {
        if (auto l = link(); !l) {
            return l.error();
        }
        ingest();
        for (auto it = latched_.begin(); it != latched_.end(); ++it) {
            if (it->trigger == trigger) {
                GyroSample found = *it;
                latched_.erase(latched_.begin(), it + 1);  // older latches are stale
                return found;
            }
        }
        if (clock.now() >= deadline) {
            update_stats([](DeviceStats& st) {
                ++st.timeouts;
                ++st.errors;
            });
            return make_error(Errc::timeout,
                              name() + ": no sample latched at trigger " + std::to_string(trigger));
        }
        clock.sleep_for(std::chrono::duration_cast<Clock::duration>(poll_interval_));
    }
}

Result<void> SimGyroDaq::do_start_stream(double rate_hz) {
    if (auto l = link(); !l) {
        return l;
    }
    station_->daq_stream(port_, rate_hz);
    return {};
}

Result<void> SimGyroDaq::do_stop_stream() {
    if (auto l = link(); !l) {
        return l;
    }
    station_->daq_stream(port_, 0.0);
    return {};
}

Result<std::vector<GyroSample>> SimGyroDaq::do_take_samples() {
    if (auto l = link(); !l) {
        return l.error();
    }
    ingest();
    return streamed_.take();
}

Result<void> SimGyroDaq::do_software_trigger(std::uint32_t trigger) {
    if (auto l = link(); !l) {
        return l;
    }
    station_->trigger(trigger);
    return {};
}

// ---------------------------------------------------------------- SimTrigger, SimEnvironment

SimTrigger::SimTrigger(std::string name, std::shared_ptr<SimStation> station)
    : TriggerTimer(std::move(name)), station_(std::move(station)) {}

Result<void> SimTrigger::link() {
    if (auto e = lost_link(*station_, *this)) {
        update_stats(count_failure);
        return fail(std::move(*e));
    }
    return {};
}

Result<TriggerEvent> SimTrigger::do_fire(std::uint32_t id) {
    if (auto l = link(); !l) {
        return l.error();
    }
    // The simulated trigger line reaches the DAQ (and, coupled, the table's latch) at once.
    const auto t = station_->clock().now();
    station_->trigger(id);
    return TriggerEvent{id, t};
}

SimEnvironment::SimEnvironment(std::string name, std::shared_ptr<SimStation> station)
    : EnvironmentSensor(std::move(name)), station_(std::move(station)) {}

Result<void> SimEnvironment::link() {
    if (auto e = lost_link(*station_, *this)) {
        update_stats(count_failure);
        return fail(std::move(*e));
    }
    return {};
}

Result<EnvironmentReading> SimEnvironment::do_read() {
    if (auto l = link(); !l) {
        return l.error();
    }
    const auto e = station_->environment();
    return EnvironmentReading{e.temperature_c, e.humidity_pct, station_time(*station_, e.t)};
}

}  // namespace gyrocal::sim::devices
