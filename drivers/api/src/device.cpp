#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "gyrocal/api/environment_sensor.hpp"
#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers {

std::string_view to_string(DeviceState state) {
    switch (state) {
        case DeviceState::unconfigured:
            return "unconfigured";
        case DeviceState::connected:
            return "connected";
        case DeviceState::active:
            return "active";
        case DeviceState::fault:
            return "fault";
    }
    return "?";
}

std::string_view to_string(DeviceKind kind) {
    switch (kind) {
        case DeviceKind::turntable:
            return "turntable";
        case DeviceKind::gyro:
            return "gyro";
        case DeviceKind::trigger:
            return "trigger";
        case DeviceKind::environment:
            return "environment";
    }
    return "?";
}

std::string_view to_string(LatchMode mode) {
    switch (mode) {
        case LatchMode::command:
            return "command";
        case LatchMode::hardware:
            return "hardware";
        case LatchMode::none:
            return "none";
    }
    return "?";
}

std::optional<LatchMode> parse_latch_mode(std::string_view text) {
    for (const LatchMode m : {LatchMode::command, LatchMode::hardware, LatchMode::none}) {
        if (text == to_string(m)) {
            return m;
        }
    }
    return std::nullopt;
}

std::optional<LatchMode> read_latch_mode(YamlMapReader& reader) {
    const auto word = reader.word("latch", {"command", "hardware", "none"});
    return word ? parse_latch_mode(*word) : std::nullopt;
}

void DeviceStats::record_latency(double ms) {
    last_latency_ms = ms;
    max_latency_ms = std::max(max_latency_ms, ms);
    std::size_t bucket = 0;
    while (bucket < kLatencyBucketsMs.size() && ms > kLatencyBucketsMs[bucket]) {
        ++bucket;
    }
    ++latency_histogram[bucket];
}

Device::Device(DeviceKind kind, std::string name) : kind_(kind), name_(std::move(name)) {}

DeviceStats Device::stats() const {
    const std::lock_guard<std::mutex> lock(stats_mutex_);
    return stats_;
}

Result<void> Device::connect() {
    if (state() == DeviceState::connected || state() == DeviceState::active) {
        return {};
    }
    auto r = noted(do_connect());
    if (r) {
        set_state(DeviceState::connected);
    }
    return r;
}

Result<void> Device::activate() {
    if (state() == DeviceState::active) {
        return {};
    }
    if (state() != DeviceState::connected) {
        return make_error(Errc::invalid_state, name_ +
                                                   ": activate needs a connected device (it is " +
                                                   std::string{to_string(state())} + ")");
    }
    auto r = noted(do_activate());
    if (r) {
        set_state(DeviceState::active);
    }
    return r;
}

void Device::deactivate() {
    if (state() == DeviceState::active) {
        do_deactivate();
        set_state(DeviceState::connected);
    }
}

void Device::disconnect() {
    if (state() != DeviceState::unconfigured) {
        deactivate();
        do_disconnect();
        set_state(DeviceState::unconfigured);
    }
}

Result<void> Device::begin_run(std::string_view run_key) {
    return noted(do_begin_run(run_key));
}

Result<void> Device::end_run(std::string_view run_key) {
    return noted(do_end_run(run_key));
}

Result<void> Device::require_active(std::string_view operation, bool connected_ok) const {
    const DeviceState s = state();
    if (s == DeviceState::active || (connected_ok && s == DeviceState::connected)) {
        return {};
    }
    return make_error(Errc::invalid_state, name_ + ": " + std::string{operation} + " needs " +
                                               (connected_ok ? "a connected" : "an active") +
                                               " device (it is " + std::string{to_string(s)} + ")");
}

Error Device::fail(Error error) {
    set_state(DeviceState::fault);
    note_error(error);
    return error;
}

void Device::note_error(const Error& error) {
    update_stats([&](DeviceStats& s) { s.last_error = error.message; });
}

// ---------------------------------------------------------------- Turntable

namespace {
Result<void> check_rate(const std::string& name, AngularRate rate, const TableLimits& limits,
                        bool allow_zero) {
    const double v = std::abs(rate.deg_s());
    if (!std::isfinite(v) || (!allow_zero && v == 0.0) || v > limits.max_rate.deg_s()) {
        return make_error(Errc::invalid_argument, name + ": rate " + std::to_string(rate.deg_s()) +
                                                      " deg/s outside the table's limit of " +
                                                      std::to_string(limits.max_rate.deg_s()) +
                                                      " deg/s");
    }
    return {};
}
}  // namespace

Result<void> Turntable::zero() {
    if (auto r = require_active("zero"); !r) {
        return r;
    }
    return noted(do_zero());
}

Result<void> Turntable::move_to(Angle target, AngularRate rate) {
    if (auto r = require_active("move_to"); !r) {
        return r;
    }
    if (auto r = check_rate(name(), rate, limits_, false); !r) {
        return r;
    }
    if (!std::isfinite(target.deg())) {
        return make_error(Errc::invalid_argument, name() + ": target is not a finite angle");
    }
    return noted(do_move_to(target, rate));
}

Result<void> Turntable::move_by(Angle delta, AngularRate rate) {
    if (auto r = require_active("move_by"); !r) {
        return r;
    }
    if (auto r = check_rate(name(), rate, limits_, false); !r) {
        return r;
    }
    if (!std::isfinite(delta.deg())) {
        return make_error(Errc::invalid_argument, name() + ": increment is not a finite angle");
    }
    return noted(do_move_by(delta, rate));
}

Result<void> Turntable::spin(AngularRate rate) {
    if (auto r = require_active("spin"); !r) {
        return r;
    }
    if (auto r = check_rate(name(), rate, limits_, true); !r) {
        return r;
    }
    return noted(do_spin(rate));
}

Result<void> Turntable::stop() {
    if (auto r = require_active("stop", true); !r) {
        return r;
    }
    return noted(do_stop());
}

Result<void> Turntable::emergency_stop() {
    // Whatever the state, try: refusing an e-stop for bookkeeping reasons is never right.
    return noted(do_emergency_stop());
}

Result<void> Turntable::clear_fault() {
    if (auto r = require_active("clear_fault", true); !r) {
        return r;
    }
    return noted(do_clear_fault());
}

Result<TablePosition> Turntable::position() {
    if (auto r = require_active("position", true); !r) {
        return r.error();
    }
    return noted(do_position());
}

Result<TableStatus> Turntable::status() {
    if (auto r = require_active("status", true); !r) {
        return r.error();
    }
    return noted(do_status());
}

Result<Pointing> Turntable::pointing() {
    if (auto r = require_active("pointing", true); !r) {
        return r.error();
    }
    return noted(do_pointing());
}

// ---------------------------------------------------------------- GyroDaq

Result<void> GyroDaq::zero() {
    if (auto r = require_active("zero"); !r) {
        return r;
    }
    return noted(do_zero());
}

Result<GyroSample> GyroDaq::read_latched(std::uint32_t trigger, Seconds timeout) {
    if (auto r = require_active("read_latched"); !r) {
        return r.error();
    }
    return noted(do_read_latched(trigger, timeout));
}

Result<void> GyroDaq::start_stream(double rate_hz) {
    if (auto r = require_active("start_stream"); !r) {
        return r;
    }
    if (!(rate_hz > 0.0) || rate_hz > 65535.0) {
        return make_error(Errc::invalid_argument,
                          name() + ": stream rate must lie in (0, 65535] Hz");
    }
    return noted(do_start_stream(rate_hz));
}

Result<void> GyroDaq::stop_stream() {
    if (auto r = require_active("stop_stream", true); !r) {
        return r;
    }
    return noted(do_stop_stream());
}

Result<std::vector<GyroSample>> GyroDaq::take_samples() {
    if (auto r = require_active("take_samples"); !r) {
        return r.error();
    }
    return noted(do_take_samples());
}

Result<void> GyroDaq::software_trigger(std::uint32_t trigger) {
    if (auto r = require_active("software_trigger"); !r) {
        return r;
    }
    return noted(do_software_trigger(trigger));
}

// ---------------------------------------------------------------- TriggerTimer

Result<TriggerEvent> TriggerTimer::fire() {
    if (auto r = require_active("fire"); !r) {
        return r.error();
    }
    const std::uint32_t id = next_id_++;
    if (next_id_ > 0xFFFFU) {
        next_id_ = 1;  // the CAN and serial links carry 16 bits; 0 means "no trigger" on them
    }
    auto event = noted(do_fire(id));
    if (!event) {
        return event;
    }
    // Every target is called even when one fails (each is a separate device); the first
    // failure is the answer, naming the trigger.
    std::optional<Error> first_failure;
    for (TriggerTarget* target : targets_) {
        update_stats([](DeviceStats& s) { ++s.requests; });
        if (auto r = target->on_trigger(id); !r) {
            update_stats([](DeviceStats& s) { ++s.errors; });
            if (!first_failure) {
                first_failure = Error{r.error().code, name() + ": trigger " + std::to_string(id) +
                                                          ": " + r.error().message};
            }
        }
    }
    if (first_failure) {
        note_error(*first_failure);
        return *first_failure;
    }
    return event;
}

Result<std::vector<TriggerEvent>> TriggerTimer::fire_train(std::size_t count, Seconds period) {
    if (!(period.count() >= 0.0)) {
        return make_error(Errc::invalid_argument, name() + ": a train needs a period >= 0");
    }
    std::vector<TriggerEvent> events;
    auto next = clock().now();
    for (std::size_t i = 0; i < count; ++i) {
        clock().sleep_until(next);
        auto e = fire();
        if (!e) {
            return e.error();
        }
        events.push_back(e.value());
        next += std::chrono::duration_cast<Clock::duration>(period);
    }
    return events;
}

// ---------------------------------------------------------------- EnvironmentSensor

Result<EnvironmentReading> EnvironmentSensor::read() {
    if (auto r = require_active("read", true); !r) {
        return r.error();
    }
    return noted(do_read());
}

}  // namespace gyrocal::drivers
