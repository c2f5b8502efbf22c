#include "gyrocal/drivers/serial/framed_gyro.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace gyrocal::drivers::serial {

namespace {

using SteadyClock = std::chrono::steady_clock;

std::chrono::milliseconds left_until(SteadyClock::time_point deadline) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline - SteadyClock::now());
}

// An ack's result (docs/protocols.md "Protocols"): 1 unknown type, 2 bad argument.
Errc ack_errc(std::uint8_t result) {
    return result == 1   ? Errc::not_supported
           : result == 2 ? Errc::invalid_argument
                         : Errc::protocol;
}

}  // namespace

FramedGyro::FramedGyro(std::string name, GyroParams params, Clock& clock)
    : GyroDaq(std::move(name)),
      params_(std::move(params)),
      clock_(clock),
      unwrapper_(params_.counter_bits),
      sequencer_(std::numeric_limits<decltype(protocol::SerialGyroSample::sequence)>::digits) {
    set_counter_bits(params_.counter_bits);
}

FramedGyro::~FramedGyro() {
    link_.close();
}

Error FramedGyro::failed(Error error) {
    update_stats([](DeviceStats& s) { ++s.errors; });
    if (error.code == Errc::io) {
        link_.close();
        return fail(std::move(error));
    }
    return error;
}

void FramedGyro::sync_framer_stats() {
    update_stats([&](DeviceStats& s) {
        s.garbage = garbage_base_ + framer_.garbage_bytes();
        s.bad_checksums = bad_crc_base_ + framer_.bad_checksums();
    });
}

Result<void> FramedGyro::do_connect() {
    if (link_.is_open()) {
        link_.close();
        update_stats([](DeviceStats& s) { ++s.reconnects; });
    }
    garbage_base_ += framer_.garbage_bytes();
    bad_crc_base_ += framer_.bad_checksums();
    framer_ = protocol::SerialFramer{};
    // A new link starts a new count: the baseline is taken again by zero().
    unwrapper_.reset();
    baseline_ = 0;
    sequencer_.reset();
    lost_carry_ = 0;
    stream_rate_hz_ = 0;
    acks_.clear();
    latched_.clear();
    latched_order_.clear();
    stream_.clear();
    if (auto r = link_.open(params_.link.device, params_.link.baud); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return r;
    }
    link_.discard_input();
    // Stopping any stream left running gives a known state and proves the DAQ answers.
    if (auto r = command(protocol::encode_stream_stop(), "stream stop"); !r) {
        link_.close();
        return r;
    }
    return {};
}

void FramedGyro::do_disconnect() {
    link_.close();
}

// A hang-up (end of file, a USB adapter unplugged): the same path is reopened with a bounded
// back-off (issue 16.4). The DAQ and its counter run on, so the unwrapper and the zero's
// baseline stay; what was in flight is gone, so the sequence restarts and the next sample says
// kLostAtReconnect samples were lost (an unknown number: a narrow counter followed through a
// move is then refused, docs/devices.md "Trigger contract"), and a stream that ran is started
// again.
Result<void> FramedGyro::reconnect(const std::string& cause) {
    if (auto r = link_.reopen(std::chrono::milliseconds(params_.link.reconnect_ms), cause); !r) {
        return failed(make_error(Errc::io, name() + ": " + r.error().message));
    }
    update_stats([](DeviceStats& s) { ++s.reconnects; });
    garbage_base_ += framer_.garbage_bytes();
    bad_crc_base_ += framer_.bad_checksums();
    framer_ = protocol::SerialFramer{};
    sequencer_.reset();
    lost_carry_ = kLostAtReconnect;
    acks_.clear();
    if (stream_rate_hz_ > 0) {
        const auto rate = static_cast<std::uint16_t>(stream_rate_hz_);
        if (auto w = link_.write(protocol::encode_frame(protocol::encode_stream_start(rate))); !w) {
            return failed(w.error());
        }
    }
    return {};
}

Result<void> FramedGyro::pump(std::chrono::milliseconds wait) {
    auto bytes = link_.read_some(wait);
    if (!bytes) {
        const std::string cause = "hung up (" + bytes.error().message + ")";
        if (auto r = reconnect(cause); !r) {
            return r;
        }
        // Errc::timeout: what was awaited is lost, the link is back; the caller may ask again
        // (a command is resent, a lost latched sample is retried by the runner).
        return make_error(Errc::timeout, name() + ": " + link_.device() + " " + cause +
                                             "; reopened, what was in flight is lost");
    }
    if (!bytes.value().empty()) {
        for (const auto& frame : framer_.push(bytes.value())) {
            accept(frame);
        }
        sync_framer_stats();
    }
    return {};
}

void FramedGyro::accept(const protocol::SerialFrame& frame) {
    using protocol::SerialType;
    if (frame.type == static_cast<std::uint8_t>(SerialType::sample)) {
        if (auto s = protocol::decode_sample(frame)) {
            accept_sample(s.value());
            return;
        }
    } else if (frame.type == static_cast<std::uint8_t>(SerialType::ack)) {
        if (auto a = protocol::decode_ack(frame)) {
            acks_.push_back(a.value());
            return;
        }
    }
    // A frame with a good CRC that is no sample or ack of the right shape: not ours.
    const std::size_t bytes = frame.payload.size() + protocol::kSerialOverhead;
    update_stats([&](DeviceStats& s) { s.garbage += bytes; });
    garbage_base_ += bytes;
}

void FramedGyro::accept_sample(const protocol::SerialGyroSample& wire) {
    const protocol::SequenceOutcome seq = sequencer_.next(wire.sequence);
    update_stats([&seq](DeviceStats& s) { protocol::count_in(s, seq); });
    if (seq.verdict != protocol::SequenceVerdict::accepted) {
        return;  // a repeat or a late frame: discarded
    }

    GyroSample s;
    s.sequence = seq.sequence;
    s.counts = unwrapper_.unwrap(wire.counter) - baseline_;
    s.angle = Angle::degrees(static_cast<double>(wire.angle_ndeg) * 1e-9);
    s.t = clock_.now();
    s.lost_before = protocol::add_lost(lost_carry_, seq.lost_before);
    lost_carry_ = 0;
    s.status = protocol::decode_gyro_status(wire.status);  // the bits stop here
    if ((wire.status & protocol::kStatusLatched) != 0) {
        s.trigger = wire.trigger_id;
        if (wire.trigger_id == kBaselineTrigger) {
            lost_carry_ = s.lost_before;  // the caller never sees it: told on the next sample
        }
        if (latched_.insert_or_assign(wire.trigger_id, s).second) {
            latched_order_.push_back(wire.trigger_id);
        }
        while (latched_order_.size() > kMaxLatched) {
            latched_.erase(latched_order_.front());
            latched_order_.pop_front();
        }
    } else {
        // The caller did not keep up if this pushes out the oldest: lost, not an error.
        if (const std::size_t dropped = stream_.push(s); dropped > 0) {
            update_stats([dropped](DeviceStats& st) { st.frames_lost += dropped; });
        }
    }
}

std::optional<GyroSample> FramedGyro::take_latched(std::uint16_t id) {
    const auto it = latched_.find(id);
    if (it == latched_.end()) {
        return std::nullopt;
    }
    GyroSample s = it->second;
    latched_.erase(it);
    std::erase(latched_order_, id);
    return s;
}

Result<void> FramedGyro::command(const protocol::SerialFrame& frame, const char* what) {
    if (!link_.is_open()) {
        return failed(make_error(Errc::io, name() + ": " + link_.device() + " is not open"));
    }
    update_stats([](DeviceStats& s) { ++s.requests; });
    const auto bytes = protocol::encode_frame(frame);
    for (int attempt = 0; attempt <= params_.link.retries; ++attempt) {
        if (attempt > 0) {
            update_stats([](DeviceStats& s) { ++s.retries; });
        }
        acks_.clear();
        const auto sent = SteadyClock::now();
        if (auto w = link_.write(bytes); !w) {
            if (auto r = reconnect("hung up (" + w.error().message + ")"); !r) {
                return r;
            }
            continue;  // nothing was sent: the next attempt sends it
        }
        const auto deadline = sent + std::chrono::milliseconds(params_.link.timeout_ms);
        bool reopened = false;
        while (!reopened && left_until(deadline).count() > 0) {
            if (auto r = pump(left_until(deadline)); !r) {
                if (r.error().code != Errc::timeout) {
                    return r;
                }
                reopened = true;  // the link hung up and is back: send it again
                break;
            }
            while (!acks_.empty()) {
                const protocol::SerialAck ack = acks_.front();
                acks_.pop_front();
                if (ack.type != frame.type) {
                    continue;  // the ack of an earlier command that timed out
                }
                // Latency is the link's real round trip: the steady clock, not station time.
                const double ms =
                    std::chrono::duration<double, std::milli>(SteadyClock::now() - sent).count();
                update_stats([&](DeviceStats& s) { s.record_latency(ms); });
                if (ack.result == 0) {
                    return {};
                }
                return failed(
                    make_error(ack_errc(ack.result),
                               name() + ": the DAQ refused " + what + " with result " +
                                   std::to_string(ack.result) +
                                   (ack.result == 1 ? " (unknown command)" : " (bad argument)")));
            }
        }
        update_stats([](DeviceStats& s) { ++s.timeouts; });
    }
    return failed(make_error(Errc::timeout,
                             name() + ": no acknowledgement of " + std::string{what} + " within " +
                                 std::to_string(params_.link.timeout_ms) + " ms (" +
                                 std::to_string(params_.link.retries + 1) + " attempts)"));
}

Result<void> FramedGyro::trigger(std::uint16_t id) {
    if (!link_.is_open()) {
        return failed(make_error(Errc::io, name() + ": " + link_.device() + " is not open"));
    }
    update_stats([](DeviceStats& s) { ++s.requests; });
    acks_.clear();
    const auto sent = SteadyClock::now();
    if (auto w = link_.write(protocol::encode_frame(protocol::encode_trigger(id))); !w) {
        if (auto r = reconnect("hung up (" + w.error().message + ")"); !r) {
            return r;
        }
        // Nothing was sent; the trigger's moment has passed: the runner fires a new one.
        return make_error(Errc::timeout, name() + ": " + link_.device() +
                                             " hung up before trigger " + std::to_string(id) +
                                             " went out; reopened");
    }
    const auto trigger_type = static_cast<std::uint8_t>(protocol::SerialType::trigger);
    const auto deadline = sent + std::chrono::milliseconds(params_.link.timeout_ms);
    while (left_until(deadline).count() > 0) {
        if (auto r = pump(left_until(deadline)); !r) {
            return r;
        }
        for (const auto& ack : acks_) {
            if (ack.type == trigger_type) {
                const double ms =
                    std::chrono::duration<double, std::milli>(SteadyClock::now() - sent).count();
                update_stats([&](DeviceStats& s) { s.record_latency(ms); });
                acks_.clear();
                if (ack.result != 0) {
                    return failed(
                        make_error(ack_errc(ack.result), name() + ": the DAQ refused trigger " +
                                                             std::to_string(id) + " with result " +
                                                             std::to_string(ack.result)));
                }
                return {};
            }
        }
        if (latched_.contains(id)) {
            return {};  // the ack was lost, the latch was not
        }
    }
    update_stats([](DeviceStats& s) { ++s.timeouts; });
    return failed(make_error(Errc::timeout, name() + ": no acknowledgement of trigger " +
                                                std::to_string(id) + " within " +
                                                std::to_string(params_.link.timeout_ms) +
                                                " ms (a trigger is not resent: it would latch "
                                                "twice)"));
}

Result<void> FramedGyro::do_zero() {
    if (auto r = command(protocol::encode_zero(), "zero"); !r) {
        return r;
    }
    take_latched(kBaselineTrigger);
    if (auto r = trigger(kBaselineTrigger); !r) {
        return r;
    }
    // The baseline latch follows its ack at once; wait for it in real time only, so that the
    // station clock (and the counter) stand where they were at the zero.
    const auto deadline = SteadyClock::now() + std::chrono::milliseconds(params_.link.timeout_ms);
    while (true) {
        if (auto s = take_latched(kBaselineTrigger)) {
            baseline_ += s->counts;
            return {};
        }
        const auto left = left_until(deadline);
        if (left.count() <= 0) {
            update_stats([](DeviceStats& st) { ++st.timeouts; });
            return failed(
                make_error(Errc::timeout, name() + ": no baseline sample after zero within " +
                                              std::to_string(params_.link.timeout_ms) + " ms"));
        }
        if (auto r = pump(left); !r) {
            return r;
        }
    }
}

Result<GyroSample> FramedGyro::do_read_latched(std::uint32_t trigger_id, Seconds timeout) {
    // The wire carries the low 16 bits of the trigger id.
    const auto id = static_cast<std::uint16_t>(trigger_id & 0xFFFFU);
    const auto deadline = clock_.now() + std::chrono::duration_cast<Clock::duration>(timeout);
    const auto poll = std::chrono::milliseconds(params_.link.poll_interval_ms);
    // The sample usually came with the trigger's acknowledgement (trigger() parsed both): taken
    // at once, not after a poll interval of waiting for bytes that already came (10 ms a
    // trigger on the real clock, 0.1 s a one-second reading).
    if (auto s = take_latched(id)) {
        s->trigger = trigger_id;
        return *s;
    }
    while (true) {
        // One poll interval of real time for the serial line (the read timeout), then the
        // station clock moves on by the same step.
        if (auto r = pump(poll); !r) {
            return r.error();
        }
        if (auto s = take_latched(id)) {
            s->trigger = trigger_id;
            return *s;
        }
        if (clock_.now() >= deadline) {
            update_stats([](DeviceStats& st) {
                ++st.timeouts;
                ++st.errors;
            });
            return make_error(Errc::timeout, name() + ": no sample latched at trigger " +
                                                 std::to_string(trigger_id) + " within " +
                                                 std::to_string(timeout.count()) + " s");
        }
        clock_.sleep_for(poll);
    }
}

Result<void> FramedGyro::do_start_stream(double rate_hz) {
    const long rate = std::lround(rate_hz);
    if (rate < 1 || rate > 0xFFFF) {
        return make_error(Errc::not_supported,
                          name() + ": the serial DAQ streams at whole rates of 1 to 65535 Hz");
    }
    auto r =
        command(protocol::encode_stream_start(static_cast<std::uint16_t>(rate)), "stream start");
    if (r) {
        stream_rate_hz_ = static_cast<int>(rate);
    }
    return r;
}

Result<void> FramedGyro::do_stop_stream() {
    stream_rate_hz_ = 0;
    return command(protocol::encode_stream_stop(), "stream stop");
}

Result<std::vector<GyroSample>> FramedGyro::do_take_samples() {
    if (auto r = pump(std::chrono::milliseconds(0)); !r) {
        return r.error();
    }
    return stream_.take();
}

Result<void> FramedGyro::do_software_trigger(std::uint32_t trigger_id) {
    if (trigger_id == kBaselineTrigger || trigger_id > 0xFFFFU) {
        return make_error(Errc::not_supported,
                          name() + ": trigger id " + std::to_string(trigger_id) +
                              " does not fit the serial link (1 to 65535; 0 is the driver's)");
    }
    // A new latch of this id replaces a stale one.
    take_latched(static_cast<std::uint16_t>(trigger_id));
    return trigger(static_cast<std::uint16_t>(trigger_id));
}

}  // namespace gyrocal::drivers::serial
