#pragma once
// The common part of every device driver: its lifecycle, its statistics, its name.
//
// Lifecycle (ros2_control's SystemInterface):
//   unconfigured ──connect()──▶ connected ──activate()──▶ active
//        ▲                          │  ▲                     │
//        └──────disconnect()────────┘  └───deactivate()──────┘
//   A link failure or a device fault moves the device to `fault`; connect() from there
//   re-establishes the link (the driver may also reconnect by itself, counting it).
//
// Public methods are non-virtual: they check the state and keep the statistics, then call the
// protected do_* hooks that talk to the device (libcamera's queueRequest → queueRequestDevice),
// so no driver can forget the common part. Copy and move are deleted: a device has one owner.
// Thread safety: one thread (the session's runner) calls a device; stats() may be read from
// any thread.

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal::drivers {

enum class DeviceState { unconfigured, connected, active, fault };
std::string_view to_string(DeviceState state);

enum class DeviceKind { turntable, gyro, trigger, environment };
std::string_view to_string(DeviceKind kind);

// Latency histogram bucket upper bounds, milliseconds (the last bucket is everything above).
inline constexpr std::array<double, 9> kLatencyBucketsMs = {1, 2, 5, 10, 20, 50, 100, 200, 500};
inline constexpr std::size_t kLatencyBucketCount = kLatencyBucketsMs.size() + 1;

struct DeviceStats {
    std::uint64_t requests = 0;
    std::uint64_t errors = 0;
    std::uint64_t timeouts = 0;
    std::uint64_t retries = 0;
    std::uint64_t reconnects = 0;
    std::uint64_t frames_lost = 0;       // samples missing from a sequence
    std::uint64_t frames_duplicate = 0;  // repeats discarded (protocol/sample_sequencer.hpp)
    std::uint64_t frames_late = 0;       // late (reordered) samples discarded
    std::uint64_t garbage = 0;           // bytes or lines discarded as not part of any frame
    std::uint64_t bad_checksums = 0;     // frames or lines rejected for CRC/checksum
    double last_latency_ms = 0.0;
    double max_latency_ms = 0.0;
    std::array<std::uint64_t, kLatencyBucketCount> latency_histogram{};
    // The last error an operation of the device returned (its message), empty if none has: what
    // an operator reads first in `gyrocal status` and `gyrocal show`.
    std::string last_error;

    void record_latency(double ms);
};

class Device {
  public:
    Device(DeviceKind kind, std::string name);
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;
    Device(Device&&) = delete;
    Device& operator=(Device&&) = delete;
    virtual ~Device() = default;

    Result<void> connect();
    Result<void> activate();
    void deactivate();
    void disconnect();

    // Called by the session's runner at the start of every run, before the run's first
    // operation, with the run's stable key ("7.4/rate=60/pointing=up/repeat=3"). Real drivers
    // may ignore it (a DAQ could log a marker); the simulator uses it to make readings depend
    // on the run alone (sim.run_scoped), so a resumed session repeats an uninterrupted one.
    Result<void> begin_run(std::string_view run_key);
    // Called after the run's last operation. The simulator (sim.run_scoped) restarts its table
    // and gyro here too, so the operations between runs meet the same state whether or not
    // the session was interrupted.
    Result<void> end_run(std::string_view run_key);

    DeviceState state() const { return state_.load(); }
    DeviceKind kind() const { return kind_; }
    const std::string& name() const { return name_; }
    DeviceStats stats() const;

  protected:
    virtual Result<void> do_connect() = 0;
    virtual Result<void> do_activate() { return {}; }
    virtual void do_deactivate() {}
    virtual void do_disconnect() = 0;
    virtual Result<void> do_begin_run(std::string_view /*run_key*/) { return {}; }
    virtual Result<void> do_end_run(std::string_view /*run_key*/) { return {}; }

    // For the public methods of the device kinds: fails unless the device is active (or, with
    // `connected_ok`, at least connected), naming the device and the operation.
    Result<void> require_active(std::string_view operation, bool connected_ok = false) const;
    // Marks the device faulted (a lost link, a device fault) and returns the error unchanged.
    Error fail(Error error);
    // Records a failed result's message as the device's last error; returns it unchanged.
    template <class T>
    Result<T> noted(Result<T> r) {
        if (!r) {
            note_error(r.error());
        }
        return r;
    }
    void note_error(const Error& error);
    void set_state(DeviceState s) { state_ = s; }

    // Statistics, updated by the driver (under a lock: stats() is read from other threads).
    template <class F>
    void update_stats(F&& f) {
        const std::lock_guard<std::mutex> lock(stats_mutex_);
        f(stats_);
    }

  private:
    DeviceKind kind_;
    std::string name_;
    std::atomic<DeviceState> state_{DeviceState::unconfigured};
    mutable std::mutex stats_mutex_;
    DeviceStats stats_;
};

}  // namespace gyrocal::drivers
