#include "gyrocal/drivers/can/socketcan_gyro.hpp"

#include <linux/can/error.h>
#include <spdlog/logger.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>

#include "gyrocal/api/protocol/gyro_status.hpp"

namespace gyrocal::drivers {

namespace {

std::chrono::nanoseconds realtime_now() {
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    return std::chrono::seconds{ts.tv_sec} + std::chrono::nanoseconds{ts.tv_nsec};
}

std::string ms_text(Seconds s) {
    return std::to_string(std::llround(s.count() * 1000.0)) + " ms";
}

}  // namespace

SocketCanGyro::SocketCanGyro(std::string name, Clock& clock, CanGyroOptions options,
                             CarrierFactory carrier, std::shared_ptr<spdlog::logger> log)
    : GyroDaq(std::move(name)),
      clock_(clock),
      options_(options),
      factory_(std::move(carrier)),
      sequencer_(std::numeric_limits<decltype(protocol::GyroSampleWire::sequence)>::digits),
      unwrapper_(options.layout.counter_bits),
      log_(std::move(log)) {
    set_counter_bits(options.layout.counter_bits);
}

SocketCanGyro::~SocketCanGyro() {
    disconnect();
    stop_receiver();
}

std::uint64_t SocketCanGyro::error_frames() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return error_frames_;
}

std::optional<std::uint8_t> SocketCanGyro::last_heartbeat() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return heartbeat_;
}

void SocketCanGyro::start_receiver() {
    stopping_ = false;
    receiver_ = std::thread([this] { receive_loop(); });
}

void SocketCanGyro::stop_receiver() {
    stopping_ = true;
    if (receiver_.joinable()) {
        receiver_.join();
    }
}

// The receive thread (docs/protocols.md "Gyro DAQ on CAN": continuous draining). Its waits are
// real time: the socket's queue fills in real time whatever the station clock does. Each time
// it finds the carrier empty it says so (idle_generation_), which a caller on a virtual clock
// waits for before it steps the clock: what the bus holds is decoded first, as a call that
// read the socket itself would have.
void SocketCanGyro::receive_loop() {
    constexpr std::chrono::milliseconds kWait{2};
    while (!stopping_) {
        const std::uint64_t generation = sync_request_.load();
        auto r = carrier_->receive(std::chrono::milliseconds{0});
        if (r && !r.value()) {
            {
                const std::lock_guard<std::mutex> lock(mutex_);
                idle_generation_ = std::max(idle_generation_, generation);
            }
            received_.notify_all();
            r = carrier_->receive(kWait);
            if (r && !r.value()) {
                continue;
            }
        }
        const std::lock_guard<std::mutex> lock(mutex_);
        if (!r) {
            if (r.error().code == Errc::protocol) {
                update_stats([](DeviceStats& st) { ++st.garbage; });
                continue;
            }
            update_stats([](DeviceStats& st) { ++st.errors; });
            receive_error_ = Error{r.error().code, name() + ": " + r.error().message};
            received_.notify_all();
            return;
        }
        const ReceivedFrame& received = *r.value();
        auto h = handle(received, clock_.now(),
                        received.kernel_time ? realtime_now() : std::chrono::nanoseconds{});
        ++frames_decoded_;
        if (!h) {
            receive_error_ = h.error();
            received_.notify_all();
            return;
        }
        received_.notify_all();
    }
}

void SocketCanGyro::reset_link_state() {
    pending_a_.reset();
    sequencer_.reset();
    lost_carry_ = 0;
    baseline_pending_ = false;
    held_.clear();
    replies_.clear();
    streaming_ = false;
}

Result<void> SocketCanGyro::do_connect() {
    stop_receiver();
    carrier_.reset();
    auto carrier = factory_();
    if (!carrier) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return Error{carrier.error().code, name() + ": " + carrier.error().message};
    }
    carrier_ = std::move(carrier).value();
    reset_link_state();
    receive_error_.reset();
    if (connected_before_) {
        update_stats([](DeviceStats& s) { ++s.reconnects; });
    }
    start_receiver();
    // Stop a stream the DAQ runs unasked (many do after power-on) before anything else, as
    // the serial gyro does (docs/protocols.md "Gyro DAQ on CAN": stream stop at connect);
    // samples streamed meanwhile are decoded (the counter follows them) and dropped.
    auto stopped = command(protocol::GyroCommand::stream_stop);
    {
        // What the DAQ streamed unasked before its reply was decoded (the counter followed
        // it); nobody asked for those samples.
        const std::lock_guard<std::mutex> lock(mutex_);
        (void)stream_.take();
    }
    if (auto r = stopped; !r) {
        if (r.error().code != Errc::timeout) {
            stop_receiver();
            carrier_.reset();
            return r;
        }
        if (log_) {
            log_->warn(
                "{}: no reply to stream stop at connect ({}); going on: the status "
                "request decides whether the DAQ is there",
                name(), r.error().message);
        }
    }
    // A reply proves the DAQ is on the bus; the counter and its baseline carry over a
    // reconnect (they are the DAQ's, not the link's).
    if (auto r = command(protocol::GyroCommand::status); !r) {
        stop_receiver();
        carrier_.reset();
        return r;
    }
    connected_before_ = true;
    return {};
}

void SocketCanGyro::do_deactivate() {
    if (streaming_ && carrier_) {
        // Best effort: the reply, if any, is read and dropped by the next call.
        (void)carrier_->send(
            protocol::encode_command(options_.layout, protocol::GyroCommand::stream_stop));
        streaming_ = false;
    }
}

void SocketCanGyro::do_disconnect() {
    stop_receiver();
    carrier_.reset();
    streaming_ = false;
}

Result<void> SocketCanGyro::send(const protocol::CanFrame& frame) {
    if (!carrier_) {
        return make_error(Errc::io, name() + ": no carrier (not connected)");
    }
    if (auto r = carrier_->send(frame); !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return fail(Error{Errc::io, name() + ": " + r.error().message});
    }
    return {};
}

Result<void> SocketCanGyro::ingest(std::unique_lock<std::mutex>& lock,
                                   std::chrono::milliseconds wait) {
    if (!carrier_) {
        return make_error(Errc::io, name() + ": no carrier (not connected)");
    }
    if (clock_.is_virtual() && !receive_error_) {
        // Catch up with what the bus holds now before the station clock moves (bounded in
        // real time: a receive thread that is gone answers with its error).
        const std::uint64_t want = ++sync_request_;
        received_.wait_for(lock, std::chrono::seconds{2},
                           [&] { return idle_generation_ >= want || receive_error_.has_value(); });
    }
    if (!receive_error_ && wait.count() > 0) {
        const std::uint64_t seen = frames_decoded_;
        received_.wait_for(lock, wait,
                           [&] { return frames_decoded_ != seen || receive_error_.has_value(); });
    }
    if (receive_error_) {
        return fail(*receive_error_);
    }
    return {};
}

Result<void> SocketCanGyro::handle(const ReceivedFrame& received, Clock::time_point now,
                                   std::chrono::nanoseconds realtime) {
    const protocol::CanFrame& f = received.frame;
    if ((f.id & protocol::kCanErrFlag) != 0) {
        ++error_frames_;
        update_stats([](DeviceStats& s) { ++s.errors; });
        if ((f.id & CAN_ERR_BUSOFF) != 0) {
            // The caller's next call faults the device (ingest): this is the receive thread.
            return make_error(Errc::fault, name() + ": the CAN controller is bus-off (" +
                                               carrier_->describe() + ")");
        }
        return {};
    }
    if ((f.id & (protocol::kCanEffFlag | protocol::kCanRtrFlag)) != 0) {
        return {};  // not one of the DAQ's frames
    }
    // The kernel's receive time, moved onto the station clock by its age. In virtual time the
    // age of a frame in real time means nothing, so the frame is stamped when it is read.
    Clock::time_point t = now;
    if (received.kernel_time && !clock_.is_virtual()) {
        const auto age = realtime - *received.kernel_time;
        if (age > std::chrono::nanoseconds::zero()) {
            t -= std::chrono::duration_cast<Clock::duration>(age);
        }
    }
    const std::uint32_t id = f.id & protocol::kCanSffMask;
    const protocol::GyroCanLayout& layout = options_.layout;
    if (id == layout.sample_id) {
        if (pending_a_) {
            update_stats([](DeviceStats& s) { ++s.errors; });  // an A whose B never came
        }
        pending_a_ = PendingA{f, t};
    } else if (id == layout.angle_id) {
        if (!pending_a_) {
            update_stats([](DeviceStats& s) { ++s.errors; });  // a B whose A never came
            return {};
        }
        const auto wire = protocol::decode_sample(layout, pending_a_->frame, f);
        const Clock::time_point t_a = pending_a_->t;
        pending_a_.reset();
        if (!wire) {
            update_stats([](DeviceStats& s) { ++s.errors; });
            return {};
        }
        handle_sample(wire.value(), t_a);
    } else if (id == layout.reply_id) {
        if (const auto reply = protocol::decode_reply(layout, f)) {
            replies_.push_back(reply.value());
        } else {
            update_stats([](DeviceStats& s) { ++s.errors; });
        }
    } else if (id == layout.heartbeat_id) {
        heartbeat_ = protocol::decode_heartbeat(layout, f);
    }
    return {};
}

void SocketCanGyro::handle_sample(const protocol::GyroSampleWire& wire, Clock::time_point t) {
    const protocol::SequenceOutcome seq = sequencer_.next(wire.sequence);
    update_stats([&seq](DeviceStats& s) { protocol::count_in(s, seq); });
    if (seq.verdict != protocol::SequenceVerdict::accepted) {
        return;  // a repeat or a late frame: discarded
    }

    GyroSample s;
    s.sequence = seq.sequence;
    s.counts = unwrapper_.unwrap(wire.counter);  // absolute until the baseline is applied
    s.angle = Angle::degrees(static_cast<double>(wire.angle_ndeg) / 1e9);
    s.t = t;
    s.status = protocol::decode_gyro_status(wire.status);  // the bits stop here
    s.lost_before = protocol::add_lost(lost_carry_, seq.lost_before);
    lost_carry_ = 0;
    const bool latched = (wire.status & protocol::kStatusLatched) != 0;
    if (latched) {
        s.trigger = wire.trigger_id;
    }

    if (baseline_pending_) {
        if (latched && wire.trigger_id == kBaselineTrigger) {
            baseline_ = s.counts;
            baseline_pending_ = false;
            lost_carry_ = s.lost_before;  // reported on the next sample the caller sees
            release_held();
        } else {
            held_.push_back(s);
        }
        return;
    }
    if (!baseline_) {
        baseline_ = s.counts;
    }
    s.counts -= *baseline_;
    deliver(std::move(s));
}

void SocketCanGyro::release_held() {
    for (GyroSample& h : held_) {
        if (!baseline_) {
            baseline_ = h.counts;
        }
        h.counts -= *baseline_;
        deliver(std::move(h));
    }
    held_.clear();
}

void SocketCanGyro::deliver(GyroSample sample) {
    if (sample.trigger) {
        if (latched_.size() >= kMaxLatchedSamples) {
            latched_.pop_front();
        }
        latched_.push_back(std::move(sample));
        return;
    }
    // The caller did not keep up if this pushes out the oldest: lost, not an error.
    if (const std::size_t dropped = stream_.push(std::move(sample)); dropped > 0) {
        update_stats([dropped](DeviceStats& s) { s.frames_lost += dropped; });
    }
}

template <class Done>
Result<void> SocketCanGyro::wait_for(Done&& done, Seconds timeout, const std::string& what) {
    const auto deadline = clock_.now() + std::chrono::duration_cast<Clock::duration>(timeout);
    std::unique_lock<std::mutex> lock(mutex_);
    if (done()) {
        return {};
    }
    // First give the answer real time to arrive before the station clock moves. A SYNC has no
    // acknowledgement: on a virtual clock, stepping time before the DAQ has even read the
    // SYNC would latch the sample (and the table) late. A real DAQ answers in milliseconds.
    const auto grace_end = std::chrono::steady_clock::now() + kAnswerGrace;
    while (std::chrono::steady_clock::now() < grace_end) {
        if (auto r = ingest(lock, kReceiveWait); !r) {
            return r;
        }
        if (done()) {
            return {};
        }
    }
    for (;;) {
        if (auto r = ingest(lock, kReceiveWait); !r) {
            return r;
        }
        if (done()) {
            return {};
        }
        if (clock_.now() >= deadline) {
            update_stats([](DeviceStats& s) { ++s.timeouts; });
            return make_error(Errc::timeout, name() + ": " + what + " within " + ms_text(timeout));
        }
        lock.unlock();
        clock_.sleep_for(std::chrono::duration_cast<Clock::duration>(options_.poll_interval));
        lock.lock();
    }
}

Result<void> SocketCanGyro::command(protocol::GyroCommand command, std::uint16_t arg) {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        std::erase_if(replies_, [command](const auto& r) { return r.first == command; });
    }
    const auto sent_at = clock_.now();
    update_stats([](DeviceStats& s) { ++s.requests; });
    if (auto r = send(protocol::encode_command(options_.layout, command, arg)); !r) {
        return r;
    }
    std::optional<std::uint8_t> result;
    auto got = wait_for(
        [&] {
            const auto it = std::find_if(replies_.begin(), replies_.end(),
                                         [command](const auto& r) { return r.first == command; });
            if (it == replies_.end()) {
                return false;
            }
            result = it->second;
            replies_.erase(it);
            return true;
        },
        options_.timeout, "no reply to " + std::string{protocol::to_string(command)});
    if (!got) {
        return got;
    }
    const double latency_ms = seconds_between(sent_at, clock_.now()) * 1000.0;
    update_stats([latency_ms](DeviceStats& s) { s.record_latency(latency_ms); });
    if (*result != 0) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        // docs/protocols.md "Protocols": 1 unknown command, 2 bad argument.
        const Errc code = *result == 1   ? Errc::not_supported
                          : *result == 2 ? Errc::invalid_argument
                                         : Errc::protocol;
        return make_error(code, name() + ": the DAQ refused " +
                                    std::string{protocol::to_string(command)} + " (error " +
                                    std::to_string(*result) + ")");
    }
    return {};
}

Result<void> SocketCanGyro::do_zero() {
    if (auto r = command(protocol::GyroCommand::zero); !r) {
        return r;
    }
    // The angle output restarted at 0; the counter did not: take its baseline from a sample
    // latched right now (see the class comment).
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        baseline_pending_ = true;
        held_.clear();
    }
    update_stats([](DeviceStats& s) { ++s.requests; });
    auto r = send(protocol::encode_sync(options_.layout, kBaselineTrigger));
    if (r) {
        r = wait_for([this] { return !baseline_pending_; }, options_.timeout,
                     "no baseline sample after the zero");
    }
    if (!r) {
        const std::lock_guard<std::mutex> lock(mutex_);
        baseline_pending_ = false;
        release_held();
    }
    return r;
}

Result<GyroSample> SocketCanGyro::do_read_latched(std::uint32_t trigger, Seconds timeout) {
    const auto wire_id = static_cast<std::uint16_t>(trigger & 0xFFFFU);
    std::optional<GyroSample> found;
    auto r = wait_for(
        [&] {
            const auto it = std::find_if(
                latched_.begin(), latched_.end(),
                [wire_id](const auto& s) { return s.trigger && *s.trigger == wire_id; });
            if (it == latched_.end()) {
                return false;
            }
            found = *it;
            latched_.erase(it);
            return true;
        },
        timeout, "no sample latched at trigger " + std::to_string(trigger));
    if (!r) {
        return r.error();
    }
    found->trigger = trigger;
    return *found;
}

Result<void> SocketCanGyro::do_start_stream(double rate_hz) {
    const auto rate = static_cast<std::uint16_t>(std::clamp(std::lround(rate_hz), 1L, 65535L));
    // Before the command: the first samples may come before its reply.
    streaming_ = true;
    if (auto r = command(protocol::GyroCommand::stream_start, rate); !r) {
        streaming_ = false;
        return r;
    }
    return {};
}

Result<void> SocketCanGyro::do_stop_stream() {
    streaming_ = false;
    return command(protocol::GyroCommand::stream_stop);
}

Result<std::vector<GyroSample>> SocketCanGyro::do_take_samples() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (auto r = ingest(lock, std::chrono::milliseconds{0}); !r) {
        return r.error();
    }
    return stream_.take();
}

Result<void> SocketCanGyro::do_software_trigger(std::uint32_t trigger) {
    update_stats([](DeviceStats& s) { ++s.requests; });
    return send(
        protocol::encode_sync(options_.layout, static_cast<std::uint16_t>(trigger & 0xFFFFU)));
}

}  // namespace gyrocal::drivers
