#pragma once
// Suspenders (DESIGN "Sessions, persistence, resume", after Bluesky's): watched conditions
// that pause a session automatically when they fail, and let it resume once they have held
// again for a settle time. Hysteresis keeps a condition sitting on its limit from toggling:
// a condition trips outside its band and clears only well inside it.
//
// Watched (clause 6.2 of the spec): temperature 20 ± 1 °C, its change at most 1 °C/h, relative
// humidity 30–75 %, and every device link. Pure logic on station time: the session feeds it
// readings of the laboratory and link events; it holds no clock and does no I/O.

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal::session {

struct SuspenderLimits {
    double temperature_low_c = 19.0;
    double temperature_high_c = 21.0;
    double temperature_hysteresis_c = 0.2;  // clears inside [low + h, high − h]
    double max_drift_c_h = 1.0;
    double drift_hysteresis_c_h = 0.2;  // clears below max − h
    double drift_window_s = 600.0;      // the drift is the change over this window
    double humidity_low_pct = 30.0;
    double humidity_high_pct = 75.0;
    double humidity_hysteresis_pct = 2.0;
    double settle_s = 300.0;  // every laboratory condition must have held this long to resume
    double poll_s = 10.0;     // between two readings of the laboratory (station time)
    // A device link is its own cause (issue 24.2): the session resumes this long after the
    // link is back and its device answers (a reconnect and a status read), not after the
    // laboratory's settle_s, and tries to reconnect every link_poll_s meanwhile.
    // The defaults resume within 2 s of the link's return: a reconnect try every 0.5 s, then
    // 1 s held.
    double link_settle_s = 1.0;
    double link_poll_s = 0.5;
};

enum class Condition { temperature, drift, humidity, link };
std::string_view to_string(Condition c);

struct Tripped {
    Condition condition;
    std::string reason;
    double since_s = 0.0;  // station time it tripped
};

class Suspenders {
  public:
    explicit Suspenders(SuspenderLimits limits = {}) : limits_(limits) {}

    const SuspenderLimits& limits() const { return limits_; }

    // A reading of the laboratory at station time t_s. Returns the conditions that tripped
    // with it (empty when nothing new failed).
    std::vector<Tripped> observe(double t_s, double temperature_c, double humidity_pct);
    // A device link failed at t_s / came back at t_s.
    void link_lost(double t_s, std::string reason);
    void link_restored(double t_s);

    // The conditions failing now.
    const std::vector<Tripped>& active() const { return active_; }
    bool any_active() const { return !active_.empty(); }
    // True once nothing fails at t_s and each condition that cleared has held for its own
    // settle time since: settle_s for the laboratory's, link_settle_s for a link.
    bool settled(double t_s) const;
    // True when a link is among the failing conditions.
    bool link_down() const { return is_active(Condition::link); }
    // Forgets the drift history (a new session, or a gap in the readings).
    void reset_history() { history_.clear(); }

  private:
    bool is_active(Condition c) const;
    void trip(Condition c, double t_s, std::string reason, std::vector<Tripped>& out);
    void clear(Condition c, double t_s);
    std::optional<double> drift_c_h(double t_s) const;

    SuspenderLimits limits_;
    std::vector<Tripped> active_;
    std::optional<double> last_clear_s_;       // when a laboratory condition last cleared
    std::optional<double> last_link_clear_s_;  // when a link last came back
    struct Sample {
        double t_s;
        double temperature_c;
    };
    std::deque<Sample> history_;
};

}  // namespace gyrocal::session
