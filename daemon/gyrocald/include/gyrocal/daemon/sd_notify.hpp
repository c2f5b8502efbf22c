#pragma once
// The systemd notification protocol (sd_notify(3)), spoken directly: one datagram to the
// AF_UNIX socket named by $NOTIFY_SOCKET. Without the variable (not under systemd, or
// Type= is not notify) every call does nothing, so the daemon runs the same in a terminal.

#include <chrono>
#include <optional>
#include <string_view>

namespace gyrocal::daemon {

// Sends `state` ("READY=1", "WATCHDOG=1", "STOPPING=1", "STATUS=…"); false when it could not.
bool sd_notify(std::string_view state);

// $WATCHDOG_USEC when it is set for this process ($WATCHDOG_PID absent or ours).
std::optional<std::chrono::microseconds> watchdog_interval();

}  // namespace gyrocal::daemon
