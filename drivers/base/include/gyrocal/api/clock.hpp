#pragma once
// The station's time base (DESIGN "Time"). Everything that waits or timestamps goes through a
// Clock, never through std::this_thread or std::chrono clocks directly, so that the same code
// runs on hardware in real time and against the simulator in virtual time.

#include <atomic>
#include <chrono>
#include <cstdint>

namespace gyrocal {

// Station time: nanoseconds since the clock's own epoch (its construction). Callers compare
// and subtract time points; they never interpret the epoch.
//
// Thread safety: now() may be called from any thread. sleep_for()/sleep_until() are called by
// the thread that owns the schedule; for VirtualClock that is the session's runner thread only,
// because sleeping is what advances virtual time.
class Clock {
  public:
    using duration = std::chrono::nanoseconds;
    using rep = duration::rep;
    using period = duration::period;
    using time_point = std::chrono::time_point<Clock, duration>;

    Clock() = default;
    Clock(const Clock&) = delete;
    Clock& operator=(const Clock&) = delete;
    virtual ~Clock() = default;

    virtual time_point now() const = 0;
    virtual void sleep_for(duration d) = 0;
    void sleep_until(time_point t);

    // True when time passes only because the program sleeps (the simulator's time).
    virtual bool is_virtual() const = 0;
};

// Hardware time: the monotonic clock, real sleeps.
class RealClock final : public Clock {
  public:
    RealClock();
    time_point now() const override;
    void sleep_for(duration d) override;
    bool is_virtual() const override { return false; }

  private:
    std::chrono::steady_clock::time_point epoch_;
};

// Simulation time: sleep_for(d) returns at once, after advancing now() by d. An hour of dwell
// costs nothing, and two runs with the same requests see the same times.
//
// Pacing (set_pace(p), p > 0): sleep_for(d) first really sleeps d/p of steady time, then
// advances now() by exactly d. now() stays purely virtual, so everything that depends on
// station time stays deterministic; pacing only lets people and tests watch or interact with a
// simulated campaign in progress. 0, the default, runs as fast as possible.
class VirtualClock final : public Clock {
  public:
    explicit VirtualClock(time_point start = time_point{});
    time_point now() const override;
    void sleep_for(duration d) override;
    bool is_virtual() const override { return true; }
    // Moves time forward without a sleeper, e.g. a test stepping the physics. Never backwards.
    void advance(duration d);
    // Moves time to t if t is later than now(); never backwards. Thread-safe, like advance().
    void advance_to(time_point t);

    // Station seconds per real second; 0 (or less) for as fast as possible. Any thread.
    void set_pace(double station_seconds_per_real_second);
    double pace() const { return pace_.load(std::memory_order_relaxed); }

  private:
    std::atomic<std::int64_t> now_ns_;
    std::atomic<double> pace_{0.0};
};

// Real time sped up by a factor: for a separately started simulator serving a daemon in near
// real time (demos), where virtual time cannot be shared across processes.
class ScaledClock final : public Clock {
  public:
    explicit ScaledClock(double speed);
    time_point now() const override;
    void sleep_for(duration d) override;
    bool is_virtual() const override { return false; }
    double speed() const { return speed_; }

  private:
    std::chrono::steady_clock::time_point epoch_;
    double speed_;
};

// Seconds between two station time points, as a double: the unit of every formula.
inline double seconds_between(Clock::time_point from, Clock::time_point to) {
    return std::chrono::duration<double>(to - from).count();
}

}  // namespace gyrocal
