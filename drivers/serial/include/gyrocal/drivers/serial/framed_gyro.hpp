#pragma once
// `serial-gyro`: the gyro DAQ's framed serial protocol (protocol/serial_gyro.hpp) over a serial
// port: zero (0x10), software trigger (0x11), stream start/stop (0x12/0x13), each acknowledged
// (0x20); samples (0x01), latched at a trigger or streamed.
//
// Every byte read goes through one protocol::SerialFramer, which resynchronises on A5 5A after
// garbage and drops frames with a bad CRC; its counters are DeviceStats::garbage (bytes) and
// bad_checksums. Samples are sorted as they arrive: a latched one is kept by its trigger id
// for read_latched(), a streamed one queued for take_samples(). The DAQ's 16- or 32-bit
// counter is unwrapped into int64 (protocol::CounterUnwrapper; every sample feeds it, so with a
// 16-bit counter the DAQ must be read — streamed — often enough that successive samples differ
// by less than 2^15 counts) and reported relative to the baseline taken at zero(). The 16-bit
// sequence numbers go through protocol::SampleSequencer (its header's table is the rule): a
// repeat is discarded (DeviceStats::frames_duplicate), a frame older than the last accepted one
// is discarded (frames_late), a gap is reported on the next sample (GyroSample::lost_before)
// and added to frames_lost. Streamed samples wait for take_samples() in a protocol::SampleQueue
// of kStreamQueueCapacity: past it the oldest are dropped and counted as lost, and the next
// sample taken says so.
//
// zero() sends 0x10, waits for its ack and then takes the count baseline from a sample latched
// by a software trigger with the reserved id 0 (the DAQ zeroes its angle output, not its free-
// running counter). A trigger is never resent (it would latch twice): a lost ack is forgiven
// when the latched sample itself arrives. Waiting for an ack uses the real-time serial read
// timeout (timeout_ms); waiting for a latched sample polls on the station clock. End of file on
// the port is Errc::io and DeviceState::fault.
//
// Lifecycle and threading as Device: unconfigured → connected (port open) → active. One thread
// calls it.

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/protocol/counter_unwrapper.hpp"
#include "gyrocal/api/protocol/sample_sequencer.hpp"
#include "gyrocal/api/protocol/serial_gyro.hpp"
#include "gyrocal/drivers/serial/config.hpp"
#include "gyrocal/drivers/serial/serial_link.hpp"

namespace gyrocal::drivers::serial {

class FramedGyro final : public GyroDaq {
  public:
    // Trigger id the driver uses for its own baseline latch at zero(); refused from callers.
    static constexpr std::uint16_t kBaselineTrigger = 0;
    // Oldest latched samples are forgotten beyond this many (streamed ones: kStreamQueueCapacity).
    static constexpr std::size_t kMaxLatched = 256;

    FramedGyro(std::string name, GyroParams params, Clock& clock);
    ~FramedGyro() override;

    const GyroParams& params() const { return params_; }

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<void> do_zero() override;
    Result<GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override;
    Result<void> do_start_stream(double rate_hz) override;
    Result<void> do_stop_stream() override;
    Result<std::vector<GyroSample>> do_take_samples() override;
    Result<void> do_software_trigger(std::uint32_t trigger) override;

  private:
    // Reads what arrives within `wait` (real time) and sorts every complete frame.
    Result<void> reconnect(const std::string& cause);
    Result<void> pump(std::chrono::milliseconds wait);
    void accept(const protocol::SerialFrame& frame);
    void accept_sample(const protocol::SerialGyroSample& wire);
    // Sends `frame` and waits for its ack, resending up to `retries` times on a timeout.
    Result<void> command(const protocol::SerialFrame& frame, const char* what);
    // Sends a trigger and waits for its ack or its latched sample (never resent).
    Result<void> trigger(std::uint16_t id);
    std::optional<GyroSample> take_latched(std::uint16_t id);
    Error failed(Error error);
    void sync_framer_stats();

    GyroParams params_;
    Clock& clock_;
    SerialLink link_;
    protocol::SerialFramer framer_;
    std::uint64_t garbage_base_ = 0;  // counts of framers replaced on reconnect
    std::uint64_t bad_crc_base_ = 0;
    protocol::CounterUnwrapper unwrapper_;
    std::int64_t baseline_ = 0;
    protocol::SampleSequencer sequencer_;  // the 16-bit wire sequence numbers
    std::uint32_t lost_carry_ = 0;         // lost before the zero's baseline sample
    int stream_rate_hz_ = 0;               // the stream running, 0 for none
    // What the next sample reports lost after a reconnect: an unknown number.
    static constexpr std::uint32_t kLostAtReconnect = protocol::kLostUnknown;
    std::deque<protocol::SerialAck> acks_;
    std::map<std::uint16_t, GyroSample> latched_;
    std::deque<std::uint16_t> latched_order_;
    protocol::SampleQueue<GyroSample> stream_;  // kStreamQueueCapacity
};

}  // namespace gyrocal::drivers::serial
