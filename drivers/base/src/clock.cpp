#include "gyrocal/api/clock.hpp"

#include <stdexcept>
#include <thread>

namespace gyrocal {

void Clock::sleep_until(time_point t) {
    const auto current = now();
    if (t > current) {
        sleep_for(t - current);
    }
}

RealClock::RealClock() : epoch_(std::chrono::steady_clock::now()) {}

Clock::time_point RealClock::now() const {
    return time_point{
        std::chrono::duration_cast<duration>(std::chrono::steady_clock::now() - epoch_)};
}

void RealClock::sleep_for(duration d) {
    if (d > duration::zero()) {
        std::this_thread::sleep_for(d);
    }
}

VirtualClock::VirtualClock(time_point start) : now_ns_(start.time_since_epoch().count()) {}

Clock::time_point VirtualClock::now() const {
    return time_point{duration{now_ns_.load(std::memory_order_acquire)}};
}

void VirtualClock::sleep_for(duration d) {
    const double p = pace();
    if (p > 0.0 && d > duration::zero()) {
        const std::chrono::duration<double, std::nano> real{static_cast<double>(d.count()) / p};
        std::this_thread::sleep_for(std::chrono::duration_cast<std::chrono::nanoseconds>(real));
    }
    advance(d);
}

void VirtualClock::advance(duration d) {
    if (d > duration::zero()) {
        now_ns_.fetch_add(d.count(), std::memory_order_acq_rel);
    }
}

void VirtualClock::advance_to(time_point t) {
    const std::int64_t target = t.time_since_epoch().count();
    std::int64_t current = now_ns_.load(std::memory_order_acquire);
    while (target > current &&
           !now_ns_.compare_exchange_weak(current, target, std::memory_order_acq_rel)) {
    }
}

void VirtualClock::set_pace(double station_seconds_per_real_second) {
    const double p = station_seconds_per_real_second;
    pace_.store(p > 0.0 ? p : 0.0, std::memory_order_relaxed);
}

ScaledClock::ScaledClock(double speed) : epoch_(std::chrono::steady_clock::now()), speed_(speed) {
    if (!(speed > 0.0)) {
        throw std::invalid_argument("ScaledClock: speed must be positive");
    }
}

Clock::time_point ScaledClock::now() const {
    const std::chrono::duration<double, std::nano> real = std::chrono::steady_clock::now() - epoch_;
    return time_point{std::chrono::duration_cast<duration>(real * speed_)};
}

void ScaledClock::sleep_for(duration d) {
    if (d > duration::zero()) {
        const std::chrono::duration<double, std::nano> real{static_cast<double>(d.count()) /
                                                            speed_};
        std::this_thread::sleep_for(std::chrono::duration_cast<std::chrono::nanoseconds>(real));
    }
}

}  // namespace gyrocal
