#pragma once
// `socketcan-gyro`: the gyro DAQ on a CAN bus (docs/protocols.md "Gyro DAQ on CAN",
// protocol/gyro_can.hpp), over a CanCarrier: SocketCAN on a station, the socket carriers of
// gyrocal-sim in tests.
//
// Lifecycle (Device): connect() opens the carrier and asks the DAQ for its status (a reply
// within `timeout` proves it is there); activate() has nothing more to do; disconnect() closes
// the carrier. A bus-off error frame or a lost link moves it to `fault`; connect() from there
// opens a fresh carrier (counted in stats.reconnects).
//
// Threading: one thread (the session's runner) calls it; a receive thread of its own, from
// connect to disconnect, drains the carrier continuously and decodes every frame under
// mutex_ (docs/protocols.md "Gyro DAQ on CAN": continuous draining), so a DAQ streaming at
// 1000 Hz cannot fill the socket's queue whatever the caller does: streamed samples wait in
// the stream buffer (its overflow rule), latched samples and replies in their own queues.
// Waits are polls on the station Clock: a short real-time wait for the receive thread
// (kReceiveWait), then clock.sleep_for(poll_interval), so the driver runs in virtual time
// against the simulator.
//
// Connect: stream stop (command 3) before anything else, as the serial gyro does (many DAQs
// stream after power-on, unasked); a DAQ that does not answer it is still connected if it
// answers the status request, and the driver says so in its device log.
//
// Samples. Frames A (counter, sequence, status, trigger id) and B (angle, sequence) are paired
// by their sequence number; an A without its B (or a B without its A) is counted in
// stats.errors and dropped. The 8-bit sequence numbers go through protocol::SampleSequencer
// (its header's table is the rule): a repeat is discarded (stats.frames_duplicate), a frame
// older than the last accepted one is discarded (stats.frames_late), a gap of N is N lost
// samples (stats.frames_lost += N, the next sample reports lost_before = N; 127 or more in a
// row cannot be told from a late frame). Streamed samples wait for take_samples() in a
// protocol::SampleQueue of kStreamQueueCapacity: past it the oldest are dropped and counted
// as lost (not an error), and the next sample taken says so. The
// 16- or 32-bit counter is unwrapped into int64 (protocol::CounterUnwrapper), which needs
// successive samples less than half the counter's range apart: 2^15 counts, about 11.8° at
// 2768 counts/°, for a 16-bit counter. Keep a stream running while the table moves if the
// counter is that short.
//
// Zero. The DAQ's angle output restarts at 0 on its zero command, but its counter runs free,
// so the count baseline is taken separately: after the zero's reply the driver sends a SYNC
// with trigger id 0 (reserved for this; the table, where it listens to SYNC, latches it too)
// and takes the counter of that latched sample as the baseline. Samples that arrive between
// the zero's reply and the baseline are held and then reported against the new baseline.
// Before the first zero(), counts are relative to the first sample received.
//
// Triggers. software_trigger() sends SYNC with the trigger id's low 16 bits (the wire's
// width); read_latched() matches those 16 bits and reports the caller's full id. A host
// trigger reaches it through software_trigger() (wire_triggers, station_devices.hpp).
//
// Error frames (CAN_ERR_FLAG) are counted in stats.errors; bus-off (CAN_ERR_BUSOFF) is a
// fault: the call that saw it returns Errc::fault and the device is in `fault`.

#include <spdlog/fwd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/protocol/counter_unwrapper.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/protocol/sample_sequencer.hpp"
#include "gyrocal/drivers/can/can_carrier.hpp"

namespace gyrocal::drivers {

struct CanGyroOptions {
    protocol::GyroCanLayout layout;
    Seconds timeout{0.5};         // a command's reply; the zero's baseline sample
    Seconds poll_interval{0.01};  // the station-clock step of every wait
};

class SocketCanGyro final : public GyroDaq {
  public:
    // Real-time wait on the carrier in each poll of a wait: short, so virtual time is not
    // held up, long enough for a local peer (the simulator's thread) to answer.
    static constexpr std::chrono::milliseconds kReceiveWait{2};
    // How long a wait lets the DAQ answer in real time before it steps the station clock.
    static constexpr std::chrono::milliseconds kAnswerGrace{100};
    // Frames ingested per call at most, so a flooded bus cannot hold a caller forever.
    static constexpr std::size_t kMaxFramesPerIngest = 4096;
    // Latched samples kept for read_latched().
    static constexpr std::size_t kMaxLatchedSamples = 256;
    // The SYNC trigger id of the zero's baseline sample.
    static constexpr std::uint16_t kBaselineTrigger = 0;

    // `log`: the host's logger for this device (HostContext::logger); null: nowhere.
    SocketCanGyro(std::string name, Clock& clock, CanGyroOptions options, CarrierFactory carrier,
                  std::shared_ptr<spdlog::logger> log = nullptr);
    ~SocketCanGyro() override;

    const CanGyroOptions& options() const { return options_; }
    // Error frames seen since construction (also in stats.errors).
    std::uint64_t error_frames() const;
    // The status bits of the last heartbeat, if one came.
    std::optional<std::uint8_t> last_heartbeat() const;

  protected:
    Result<void> do_connect() override;
    void do_deactivate() override;
    void do_disconnect() override;
    Result<void> do_zero() override;
    Result<GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override;
    Result<void> do_start_stream(double rate_hz) override;
    Result<void> do_stop_stream() override;
    Result<std::vector<GyroSample>> do_take_samples() override;
    Result<void> do_software_trigger(std::uint32_t trigger) override;

  private:
    struct PendingA {
        protocol::CanFrame frame;
        Clock::time_point t;
    };

    Result<void> send(const protocol::CanFrame& frame);
    // Waits up to `wait` of real time for the receive thread to decode a frame; the error
    // that stopped it (a lost link, bus-off), if any. Caller holds `lock` on mutex_.
    Result<void> ingest(std::unique_lock<std::mutex>& lock, std::chrono::milliseconds wait);
    // The receive thread: drains the carrier until stopping_ or a link error.
    void receive_loop();
    void start_receiver();
    void stop_receiver();
    Result<void> handle(const ReceivedFrame& received, Clock::time_point now,
                        std::chrono::nanoseconds realtime_now);
    void handle_sample(const protocol::GyroSampleWire& wire, Clock::time_point t);
    void deliver(GyroSample sample);
    // Reports the samples held during a zero against the (new or kept) baseline.
    void release_held();
    // Polls until done() or `timeout` of station time passes (Errc::timeout naming `what`).
    template <class Done>
    Result<void> wait_for(Done&& done, Seconds timeout, const std::string& what);
    Result<void> command(protocol::GyroCommand command, std::uint16_t arg = 0);
    void reset_link_state();

    Clock& clock_;
    CanGyroOptions options_;
    CarrierFactory factory_;
    std::unique_ptr<CanCarrier> carrier_;
    bool connected_before_ = false;
    std::atomic<bool> streaming_{false};  // read by the receive thread

    std::optional<PendingA> pending_a_;
    protocol::SampleSequencer sequencer_;  // the 8-bit wire sequence numbers
    std::uint32_t lost_carry_ = 0;         // lost before a sample the caller does not see
    protocol::CounterUnwrapper unwrapper_;
    std::optional<std::int64_t> baseline_;
    bool baseline_pending_ = false;
    std::vector<GyroSample> held_;  // counts absolute, while the baseline is pending

    protocol::SampleQueue<GyroSample> stream_;  // kStreamQueueCapacity
    std::deque<GyroSample> latched_;
    std::vector<std::pair<protocol::GyroCommand, std::uint8_t>> replies_;
    std::optional<std::uint8_t> heartbeat_;
    std::uint64_t error_frames_ = 0;

    std::shared_ptr<spdlog::logger> log_;
    // Guards every decoded state above (the receive thread writes it, the caller reads it).
    mutable std::mutex mutex_;
    std::condition_variable received_;  // a frame was decoded, or the thread stopped
    std::uint64_t frames_decoded_ = 0;
    // A caller's request to catch up (sync_request_) and the last one the receive thread met
    // with an empty carrier (idle_generation_, under mutex_).
    std::atomic<std::uint64_t> sync_request_{0};
    std::uint64_t idle_generation_ = 0;
    std::optional<Error> receive_error_;
    std::atomic<bool> stopping_{false};
    std::thread receiver_;
};

}  // namespace gyrocal::drivers
