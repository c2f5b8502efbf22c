#pragma once
// Replay (`gyrocal-sim --replay DIR`, docs/simulator.md "Record and replay"): one capture served
// back on the endpoint it was recorded on, after gpsd's gpsfake. The capture is one ordered script
// for the whole link (every connection of it, as a CAN bus is one medium):
//
//   `+ N`       waits for the Nth connection to be accepted;
//   `> N bytes` waits for the host to send exactly these bytes on connection N (however the
//               host splits or joins its writes);
//   `< N bytes` sends them on N, at their recorded delay after the last host event (scaled by
//               the header's clock), or at once when the host has already sent its next bytes:
//               replies, and streams such as a CAN sample after its SYNC, keep their order;
//   `- N host`  waits for the host to close N; `- N device` closes it.
//
// The first thing the host does that the script does not have next (other bytes, bytes
// after the end, a close, bytes on another connection while the expected one stays silent
// for kReplayStallMs) is a divergence: one error naming the capture file, line and column and
// both byte strings, every connection closed at once, and every later one closed as soon as
// it is accepted. The host sees its link go, never a hang.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/sim/capture.hpp"

namespace gyrocal::sim {

inline constexpr int kReplayStallMs = 2000;
inline constexpr std::size_t kReplayMaxPendingBytes = std::size_t{1} << 20;

// Lifecycle: made (listening where the capture says) → start() → stop(). Its one thread does
// all the serving; report() is called on that thread; failed() and summary() on any thread.
class ReplayServer {
  public:
    using Report = std::function<void(const std::string&)>;

    // modbus_tcp: on the header's `tcp HOST:PORT` (port 0: ephemeral); can (unix): at
    // runtime_dir/can0.sock. Throws std::runtime_error for a link it cannot serve
    // (ptys, a socket pair) and std::system_error when it cannot listen.
    ReplayServer(Capture capture, const std::filesystem::path& runtime_dir, Report report);
    ReplayServer(const ReplayServer&) = delete;
    ReplayServer& operator=(const ReplayServer&) = delete;
    ~ReplayServer();

    const std::string& link() const { return capture_.header.link; }
    const std::string& endpoint() const { return endpoint_; }
    void start();
    void stop();  // idempotent; joins

    bool failed() const { return failed_.load(); }
    bool complete() const { return complete_.load(); }
    // "FILE: replayed all 1234 records" or where it stopped and why.
    std::string summary() const;

  private:
    struct Connection {
        int fd = -1;
        std::vector<std::uint8_t> pending;  // bytes from the host not yet matched
        bool eof = false;
        bool done = false;  // its close played (`- N host` or `- N device`)
    };
    using steady = std::chrono::steady_clock;

    void loop();
    void accept_client();
    void read_client(std::size_t index);
    // Plays records from the cursor while it can; the time to wait (ms, -1: no limit).
    int advance();
    void anchor(std::size_t record);
    void fail(const std::string& message);
    std::string where(std::size_t record, int column_offset = 0) const;
    Connection* connection(int number);

    Capture capture_;
    Report report_;
    bool seqpacket_ = false;
    double speed_ = 1.0;  // station seconds per real second; 0: send at once (virtual)
    std::string endpoint_;
    std::string unlink_path_;
    int listen_fd_ = -1;
    int stop_fd_ = -1;
    std::vector<Connection> connections_;  // index = connection number − 1
    std::size_t cursor_ = 0;
    std::size_t matched_ = 0;  // bytes of records[cursor_] (a `>`) matched already
    steady::time_point anchor_real_{};
    std::int64_t anchor_t_ns_ = 0;
    steady::time_point stalled_since_{};
    bool stalled_ = false;
    std::atomic<bool> failed_{false};
    std::atomic<bool> complete_{false};
    mutable std::mutex summary_mutex_;
    std::string failure_;
    std::thread thread_;
};

}  // namespace gyrocal::sim
