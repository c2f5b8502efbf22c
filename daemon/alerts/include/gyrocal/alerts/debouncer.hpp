#pragma once
// The alerts' rate limit (docs/console.md "Alerts"): per session at most `per_window` alerts in any
// sliding window (60 s), summaries included, so a flapping link cannot flood a phone. What is
// held back is counted by kind and goes out as one summary as soon as the window has room again
// (before any newer alert, and at most one summary per window), so nothing is silently lost. Pure:
// the caller passes the time, so it is tested in virtual time. Not thread-safe; the daemon calls it
// on its event loop.

#include <chrono>
#include <cstddef>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal::alerts {

class Debouncer {
  public:
    using TimePoint = std::chrono::steady_clock::time_point;
    using Duration = std::chrono::steady_clock::duration;

    // Alerts held back since the last summary, by kind.
    using HeldBack = std::map<std::string, std::size_t>;
    struct Decision {
        std::optional<HeldBack> summary;  // to send first: it took a place in the window
        bool send = false;                // the alert itself may go
    };

    explicit Debouncer(std::size_t per_window, Duration window = std::chrono::seconds(60));

    // An alert of `kind` for `session` at `now`: whether it goes, and a summary due before it.
    Decision admit(const std::string& session, const std::string& kind, TimePoint now);
    // The summaries due at `now` (sessions with alerts held back and room in their window),
    // each taking its place in the window.
    std::vector<std::pair<std::string, HeldBack>> flush(TimePoint now);
    // Forgets a session with nothing held back and nothing in its window any more.
    void forget_if_idle(const std::string& session, TimePoint now);

    bool tracks(const std::string& session) const { return sessions_.count(session) > 0; }
    std::size_t sessions() const { return sessions_.size(); }
    Duration window() const { return window_; }

  private:
    struct PerSession {
        std::deque<TimePoint> sent;  // the alerts sent within the window, oldest first
        HeldBack held;
        std::optional<TimePoint> last_summary;
    };
    void expire(PerSession& s, TimePoint now) const;
    bool summary_due(const PerSession& s, TimePoint now) const;

    std::size_t per_window_;
    Duration window_;
    std::map<std::string, PerSession> sessions_;
};

}  // namespace gyrocal::alerts
