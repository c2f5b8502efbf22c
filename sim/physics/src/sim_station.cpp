#include "gyrocal/sim/sim_station.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace gyrocal::sim {

namespace {
// Bound on a port's unread samples, like a DAQ's FIFO: past it the oldest are dropped and
// counted as overruns (200 Hz for over eight minutes).
constexpr std::size_t kQueueLimit = 100000;
constexpr std::uint64_t kTableSeedSalt = 0x7AB1E0000ULL;
constexpr std::uint64_t kGyroSeedSalt = 0x6E50000ULL;
}  // namespace

SimStation::SimStation(const SimParams& params, Clock& clock)
    : params_(params),
      clock_(clock),
      epoch_(clock.now()),
      origin_(epoch_),
      table_(params.turntable, mix64(params.seed ^ kTableSeedSalt)),
      gyro_(params.gyro, params.site, mix64(params.seed ^ kGyroSeedSalt)),
      env_(params.environment) {}

double SimStation::now_s() const {
    return seconds_between(epoch_, clock_.now());
}

double SimStation::model_now_s() const {
    return seconds_between(origin_, clock_.now());
}

double SimStation::station_time(double model_t) const {
    if (origin_ == epoch_) {
        return model_t;
    }
    // Through the clock's nanoseconds, so that a model time read at now() maps back onto
    // exactly now_s().
    const auto since_origin =
        std::chrono::round<Clock::duration>(std::chrono::duration<double>(model_t));
    return seconds_between(epoch_, origin_ + since_origin);
}

GyroReading SimStation::reading_locked() const {
    GyroReading r = gyro_.reading();
    r.t = station_time(r.t);
    return r;
}

void SimStation::begin_run(std::string_view run_key) {
    if (!params_.run_scoped) {
        return;
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    const Clock::time_point start = clock_.now();
    TurntableParams table_params = params_.turntable;
    table_params.initial_pointing = table_.pointing(seconds_between(origin_, start));
    const std::uint64_t key = fnv1a64(run_key);
    origin_ = start;
    table_ = TurntableModel(table_params, mix64(mix64(params_.seed ^ kTableSeedSalt) ^ key));
    table_.set_remote(remote_);
    gyro_ = GyroModel(params_.gyro, params_.site, mix64(mix64(params_.seed ^ kGyroSeedSalt) ^ key));
    t_ = 0.0;
    latch_.reset();
    latches_.clear();
    for (auto& port : ports_) {
        // Samples from before the run are meaningless. Hand their sequence numbers out again,
        // unless a later one has been (an unlatched read), so a reader sees no gap.
        if (!port.queue.empty() && port.queue.back().sequence + 1 == port.sequence) {
            port.sequence = port.queue.front().sequence;
        }
        port.queue.clear();
        if (port.rate_hz > 0.0) {
            port.next_tick = 1;  // the first tick strictly after the new origin
        }
    }
}

std::uint8_t SimStation::gyro_status_locked(double station_t) const {
    std::uint8_t bits = 0;
    for (const GyroStatusWindow& w : gyro_status_) {
        if (station_t >= w.start_s && station_t < w.start_s + w.duration_s) {
            bits |= w.bits;
        }
    }
    return bits;
}

std::uint8_t SimStation::daq_status() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return gyro_status_locked(now_s());
}

void SimStation::push_locked(DaqPort& port, GyroSample sample) {
    const double t = station_time(sample.reading.t);
    for (const GyroStatusWindow& w : gyro_status_) {
        if (w.lose_frame && t >= w.start_s && t < w.start_s + w.duration_s) {
            ++port.sequence;  // the number of a frame that never reaches the host
        }
    }
    sample.sequence = port.sequence++;
    sample.status |= gyro_status_locked(t);
    if (port.queue.size() >= kQueueLimit) {
        port.queue.pop_front();
        ++port.overruns;
    }
    port.queue.push_back(sample);
}

void SimStation::advance_locked(double t) {
    if (!(t > t_)) {
        return;
    }
    // Emit streamed samples tick by tick, in time order across the ports.
    while (true) {
        DaqPort* next = nullptr;
        double next_t = std::numeric_limits<double>::infinity();
        for (auto& port : ports_) {
            if (port.rate_hz > 0.0) {
                const double tick = static_cast<double>(port.next_tick) / port.rate_hz;
                if (tick < next_t) {
                    next_t = tick;
                    next = &port;
                }
            }
        }
        if (next == nullptr || next_t > t) {
            break;
        }
        if (next_t > t_) {
            gyro_.advance(next_t, table_);
            t_ = next_t;
        }
        push_locked(*next, GyroSample{0, 0, false, reading_locked()});
        ++next->next_tick;
    }
    gyro_.advance(t, table_);
    table_.forget_before(t);
    t_ = t;
}

Result<void> SimStation::move_to(double target_deg, double rate_deg_s) {
    return at_now([&](double now) { return table_.move_to(now, target_deg, rate_deg_s); });
}

Result<void> SimStation::move_by(double delta_deg, double rate_deg_s) {
    return at_now([&](double now) { return table_.move_by(now, delta_deg, rate_deg_s); });
}

Result<void> SimStation::spin(double rate_deg_s) {
    return at_now([&](double now) { return table_.spin(now, rate_deg_s); });
}

Result<void> SimStation::stop() {
    return at_now([&](double now) { return table_.stop(now); });
}

void SimStation::emergency_stop() {
    at_now([&](double now) { table_.emergency_stop(now); });
}

Result<void> SimStation::clear_fault() {
    return at_now([&](double now) { return table_.clear_fault(now); });
}

Result<void> SimStation::zero_table() {
    return at_now([&](double now) { return table_.zero(now); });
}

Result<void> SimStation::set_pointing(Pointing pointing) {
    return at_now([&](double now) { return table_.set_pointing(now, pointing); });
}

TableSnapshot SimStation::table() {
    return at_now([&](double now) {
        return TableSnapshot{station_time(now), table_.position(now), table_.rate(now),
                             table_.target(),   table_.status(now),   table_.pointing(now)};
    });
}

std::optional<TableLatch> SimStation::table_latch() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return latch_;
}

std::vector<TableLatch> SimStation::table_latches(std::size_t n) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto count = static_cast<std::ptrdiff_t>(std::min(n, latches_.size()));
    return {latches_.begin(), latches_.begin() + count};
}

int SimStation::open_daq_port() {
    const std::lock_guard<std::mutex> lock(mutex_);
    ports_.emplace_back();
    return static_cast<int>(ports_.size() - 1);
}

void SimStation::daq_zero() {
    at_now([&](double /*now*/) { gyro_.zero(); });
}

void SimStation::daq_stream(int port, double rate_hz) {
    at_now([&](double now) {
        DaqPort& p = ports_.at(static_cast<std::size_t>(port));
        p.rate_hz = rate_hz > 0.0 ? rate_hz : 0.0;
        if (p.rate_hz > 0.0) {
            // The first tick strictly after now, on the grid n / rate.
            p.next_tick = static_cast<std::uint64_t>(std::floor(now * p.rate_hz)) + 1U;
        }
    });
}

std::vector<GyroSample> SimStation::daq_drain(int port) {
    return at_now([&](double /*now*/) {
        DaqPort& p = ports_.at(static_cast<std::size_t>(port));
        std::vector<GyroSample> out(p.queue.begin(), p.queue.end());
        p.queue.clear();
        return out;
    });
}

GyroSample SimStation::daq_read(int port) {
    return at_now([&](double /*now*/) {
        DaqPort& p = ports_.at(static_cast<std::size_t>(port));
        return GyroSample{p.sequence++, 0, false, reading_locked()};
    });
}

std::uint64_t SimStation::daq_overruns(int port) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return ports_.at(static_cast<std::size_t>(port)).overruns;
}

void SimStation::trigger(std::uint32_t trigger_id) {
    at_now([&](double now) {
        const GyroReading r = reading_locked();
        for (auto& port : ports_) {
            push_locked(port, GyroSample{0, trigger_id, true, r});
        }
        if (params_.coupled_trigger) {
            record_latch_locked(trigger_id, now);
        }
    });
}

void SimStation::latch_table(std::uint32_t trigger_id) {
    if (params_.coupled_trigger) {
        bool latched = false;
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            latched = latch_ && latch_->trigger_id == trigger_id;
        }
        if (!latched) {  // else the line has fired for this id already (a host trigger's DAQ)
            trigger(trigger_id);
        }
        return;
    }
    at_now([&](double now) { record_latch_locked(trigger_id, now); });
}

void SimStation::record_latch_locked(std::uint32_t trigger_id, double now) {
    latch_ =
        TableLatch{trigger_id, station_time(now), table_.position(now), table_.status(now).bits()};
    latches_.push_front(*latch_);
    if (latches_.size() > kLatchHistory) {
        latches_.pop_back();
    }
}

EnvironmentReading SimStation::environment() {
    const std::lock_guard<std::mutex> lock(mutex_);
    const double now = now_s();
    return {now, env_.temperature_c(now), env_.humidity_pct(now)};
}

void SimStation::inject_stall() {
    at_now([&](double now) { table_.inject_stall(now); });
}

void SimStation::inject_drive_fault() {
    at_now([&](double now) { table_.inject_drive_fault(now); });
}

void SimStation::inject_short_of_position(double arcsec) {
    const std::lock_guard<std::mutex> lock(mutex_);
    table_.inject_short_of_position(arcsec);
}

void SimStation::press_estop() {
    at_now([&](double now) { table_.press_estop(now); });
}

void SimStation::release_estop() {
    const std::lock_guard<std::mutex> lock(mutex_);
    table_.release_estop();
}

void SimStation::set_remote(bool remote) {
    const std::lock_guard<std::mutex> lock(mutex_);
    remote_ = remote;
    table_.set_remote(remote);
}

void SimStation::add_temperature_excursion(double delta_c, double ramp_s, double hold_s) {
    const std::lock_guard<std::mutex> lock(mutex_);
    env_.add_temperature_excursion({now_s(), delta_c, ramp_s, hold_s});
}

void SimStation::add_humidity_excursion(double delta_pct, double ramp_s, double hold_s) {
    const std::lock_guard<std::mutex> lock(mutex_);
    env_.add_humidity_excursion({now_s(), delta_pct, ramp_s, hold_s});
}

void SimStation::add_temperature_excursion(const Excursion& e) {
    const std::lock_guard<std::mutex> lock(mutex_);
    env_.add_temperature_excursion(e);
}

void SimStation::add_humidity_excursion(const Excursion& e) {
    const std::lock_guard<std::mutex> lock(mutex_);
    env_.add_humidity_excursion(e);
}

void SimStation::add_link_loss(const LinkLossWindow& window) {
    const std::lock_guard<std::mutex> lock(mutex_);
    link_losses_.push_back(window);
}

void SimStation::add_gyro_status(const GyroStatusWindow& window) {
    const std::lock_guard<std::mutex> lock(mutex_);
    gyro_status_.push_back(window);
}

bool SimStation::link_lost(drivers::DeviceKind device, double t_s) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(link_losses_.begin(), link_losses_.end(), [&](const LinkLossWindow& w) {
        return w.device == device && t_s >= w.start_s && t_s < w.start_s + w.duration_s;
    });
}

bool SimStation::link_lost(drivers::DeviceKind device) const {
    return link_lost(device, now_s());
}

void SimStation::set_counter_near_wrap(std::uint32_t counts_before_wrap) {
    at_now([&](double /*now*/) { gyro_.set_counter_near_wrap(counts_before_wrap); });
}

Truth SimStation::truth() {
    return at_now([&](double now) {
        const GyroReading r = gyro_.reading();
        return Truth{station_time(now), table_.true_angle(now), table_.position(now), r.sensed_deg,
                     gyro_.k_true(),    gyro_.bias_deg_h(),     table_.moves()};
    });
}

}  // namespace gyrocal::sim
