#pragma once
// The loggers a host hands its devices (HostContext::logger): each a named child of the host's
// log, as ros2_control hands each component `logger.get_child(name)`, behind a rate limit, so
// that a device failing every 20 ms cannot flood the journal (STYLE "Errors and ownership").
// A plugin logs through its logger only, never to the standard streams nor through spdlog's
// default logger.
//
// The rate limit (spdlog has none) is a sink in front of the host's sinks. Lines are keyed by
// logger, level and shape: the text with every run of digits read as one digit, so "read at 17
// failed (errno 110)" and "read at 30 failed (errno 110)" are one key, and "cannot open" another.
// In each window (limit.window, from a key's first line) a key passes its first limit.lines
// lines and holds back the rest; the first line of that key's next window, or the next line of
// any key after its window has passed, flush() after it, or the sink's end, is preceded by
//   "suppressed K similar lines in W s; the last: <the last line held back>"
// at the held-back lines' level. Time is the clock's (the station clock: a simulated campaign's
// log has what a real one's would). Thread-safe: any thread may log through one logger.

#include <spdlog/fwd.h>

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/clock.hpp"

namespace gyrocal::drivers {

struct LogRateLimit {
    std::size_t lines = 3;                              // passed per key and window
    Clock::duration window = std::chrono::seconds{10};  // from a key's first line
};

// The rate limit as a sink writing to `targets` (each at its own level). `clock` must outlive it.
std::shared_ptr<spdlog::sinks::sink> make_rate_limited_sink(
    std::vector<std::shared_ptr<spdlog::sinks::sink>> targets, LogRateLimit limit,
    const Clock& clock);

// A device's logger: named `name`, or "<parent's name>.<name>" when the parent has a name
// (ros2_control's get_child), at the parent's level and flush level, writing to the parent's
// sinks through make_rate_limited_sink. Without a parent its lines go nowhere (a device made
// outside a host, e.g. by a test). `clock` must outlive it.
std::shared_ptr<spdlog::logger> make_device_logger(const std::shared_ptr<spdlog::logger>& parent,
                                                   std::string_view name, LogRateLimit limit,
                                                   const Clock& clock);

// The shape of a line that keys the rate limit: every run of digits becomes one '#'.
std::string log_line_shape(std::string_view text);

}  // namespace gyrocal::drivers
