#pragma once
// The daemon's log (spdlog): to stderr with timestamps, to journald (stderr lines with the
// sd-daemon(3) "<priority>" prefix, which journald turns into the entry's priority; no
// library needed), or to a rotating file.

#include <memory>

#include "gyrocal/daemon/config.hpp"

namespace spdlog {
class logger;
}

namespace gyrocal::daemon {

// Makes the logger and installs it as spdlog's default. Throws spdlog::spdlog_ex when the log
// file cannot be opened.
std::shared_ptr<spdlog::logger> make_logger(const LogConfig& config);

}  // namespace gyrocal::daemon
