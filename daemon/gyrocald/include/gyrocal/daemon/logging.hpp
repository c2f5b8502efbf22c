#pragma once
// The daemon's log (spdlog): to stderr with timestamps, to journald (stderr lines with the
// sd-daemon(3) "<priority>" prefix, which journald turns into the entry's priority; no
// library needed), or to a rotating file. A station's devices log to the same sinks under
// their own names ("bay-2.turntable: …"), rate-limited (drivers::HostContext::logger).

#include <spdlog/fwd.h>

#include <memory>
#include <string>

#include "gyrocal/daemon/config.hpp"

namespace gyrocal::daemon {

// Makes the logger and installs it as spdlog's default. Throws spdlog::spdlog_ex when the log
// file cannot be opened.
std::shared_ptr<spdlog::logger> make_logger(const LogConfig& config);

// The log a station's devices are lent (drivers::HostContext::log): spdlog's default logger
// (the daemon's, once make_logger has run) under the station's name.
std::shared_ptr<spdlog::logger> station_log(const std::string& station);

}  // namespace gyrocal::daemon
