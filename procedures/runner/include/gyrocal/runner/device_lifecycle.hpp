#pragma once
// One device lifecycle (issue 29 item 2) for everything that brings a station's devices up:
// the daemon's station probe (connect, then let go), the runner before its first op (connect
// and activate), and a session after a lost link (restart what is not active). One policy for
// the retries, and one form of the error: the first device that failed, the step, the number
// of tries and the driver's own error, kept whole (none of the callers may drop it).
//
// Threads: called by whoever owns the devices (the session's thread, the probe on the loop
// before the socket listens); the devices are not shared while it runs.

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/result.hpp"

namespace gyrocal::runner {

struct LifecyclePolicy {
    bool activate = true;  // connected → active too; a probe stops at connected
    // A device not active is disconnected first: after a lost link its driver's state may say
    // connected for a link that is gone (the session's reconnect).
    bool restart = false;
    // Tries per step. Only a link error (timeout, io, protocol: the device may answer next
    // time) is tried again; any other error (a fault, a refused parameter) is final at once.
    int attempts = 1;
    Clock::duration retry_delay{};  // slept on the clock between two tries
};

// Which device could not be brought up, at which step, after how many tries, and why.
struct DeviceFailure {
    std::string device;
    std::string step;  // "connect" or "activate"
    int attempts = 0;
    Error cause;  // the driver's error, unchanged
    // What the callers return and show: the cause's code, "<device>: <step>: <message>"
    // ("io: turntable: connect: connection refused" described).
    Error error() const;
};

// A link error: the device did not answer, or its link failed, or its answer was garbled.
bool is_link_error(Errc code);

// Brings `devices` up in order (turntable first, as StationDevices::all() gives them) and
// stops at the first that fails: nothing when all are up. An active device is left as it is.
// `clock` sleeps the retry delay; null: no delay.
std::optional<DeviceFailure> bring_up(const std::vector<drivers::Device*>& devices,
                                      const LifecyclePolicy& policy, Clock* clock = nullptr);

// Disconnects every device (deactivating an active one first).
void let_go(const std::vector<drivers::Device*>& devices);

}  // namespace gyrocal::runner
