#pragma once
// The systemd watchdog's policy (docs/systemd.md "The unit"): the daemon pings only while
// every live session's thread shows a sign of life within the stall limit, at most every half
// interval, and its tick runs four times per interval (twice a second when that is shorter).
// Pure: the caller gives the time and the heartbeats, and sends WATCHDOG=1 when told to. On
// the event loop.

#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gyrocal::daemon {

class Watchdog {
  public:
    using Clock = std::chrono::steady_clock;
    // `interval`: WATCHDOG_USEC, none when systemd does not watch; `stall_s`: the longest a
    // session's thread may be silent (watchdog_stall_s).
    Watchdog(std::optional<std::chrono::microseconds> interval, double stall_s)
        : interval_(interval), stall_s_(stall_s) {}

    const std::optional<std::chrono::microseconds>& interval() const { return interval_; }

    // The sessions (id, last heartbeat) silent past the stall limit at `now`.
    std::vector<std::string> stalled(
        Clock::time_point now,
        const std::vector<std::pair<std::string, Clock::time_point>>& heartbeats) const;
    // True when a ping is due at `now` with these heartbeats (the caller then pings and calls
    // pinged(now)). A stalled session is logged, once per call, and withholds the ping.
    bool ping_due(Clock::time_point now,
                  const std::vector<std::pair<std::string, Clock::time_point>>& heartbeats) const;
    void pinged(Clock::time_point now) { last_ping_ = now; }
    // The tick's period: 500 ms, or a quarter of the interval when that is shorter.
    std::chrono::microseconds tick_period() const;

  private:
    std::optional<std::chrono::microseconds> interval_;
    double stall_s_;
    Clock::time_point last_ping_{};
};

}  // namespace gyrocal::daemon
