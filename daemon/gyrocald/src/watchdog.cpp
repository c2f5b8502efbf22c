#include "gyrocal/daemon/watchdog.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace gyrocal::daemon {

std::vector<std::string> Watchdog::stalled(
    Clock::time_point now,
    const std::vector<std::pair<std::string, Clock::time_point>>& heartbeats) const {
    std::vector<std::string> out;
    for (const auto& [id, beat] : heartbeats) {
        if (now - beat > std::chrono::duration<double>(stall_s_)) {
            out.push_back(id);
        }
    }
    return out;
}

bool Watchdog::ping_due(
    Clock::time_point now,
    const std::vector<std::pair<std::string, Clock::time_point>>& heartbeats) const {
    if (!interval_) {
        return false;
    }
    const auto silent = stalled(now, heartbeats);
    for (const auto& id : silent) {
        spdlog::error(
            "session {}: its thread has been silent for more than {} s; withholding the "
            "watchdog ping",
            id, stall_s_);
    }
    return silent.empty() && now - last_ping_ >= *interval_ / 2;
}

std::chrono::microseconds Watchdog::tick_period() const {
    auto period = std::chrono::microseconds(500000);
    if (interval_) {
        period = std::min(period, *interval_ / 4);
    }
    return period;
}

}  // namespace gyrocal::daemon
