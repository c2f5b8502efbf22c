#pragma once
// What the station's devices did, as the record shows it (issue 10): per device, per run, in
// the journal (journal::RunDeviceStats), live in `gyrocal status`, and summed over a session's
// committed runs in `gyrocal show`.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gyrocal/api/device.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/journal/journal.hpp"

namespace gyrocal::session {

// A station's devices with the role each plays, turntable first; absent ones are left out.
struct RoleDevice {
    std::string role;
    const drivers::Device* device = nullptr;
};
std::vector<RoleDevice> station_roles(const drivers::StationDevices& devices);

// The counts of `now` less those of `before` (each device's counters only grow), and the last
// error if it changed since `before`, else empty.
drivers::DeviceStats stats_since(const drivers::DeviceStats& now,
                                 const drivers::DeviceStats& before);

// Adds the counts of `more` to `sum`; the last error is `more`'s where it has one.
void add_stats(drivers::DeviceStats& sum, const drivers::DeviceStats& more);

// {requests, errors, timeouts, retries, reconnects, frames_lost, frames_duplicate, frames_late,
// garbage, bad_checksums, last_error}; with `latency`, also last and max latency in ms.
nlohmann::ordered_json stats_json(const drivers::DeviceStats& s, bool latency);

// Per role, the sum over every stored run, in the order the roles first appear:
// [{role, device, runs, <stats_json>}].
nlohmann::ordered_json stats_totals(const std::vector<journal::RunDeviceStats>& runs);

// One line for a person: "requests 1204, retries 2, timeouts 1, reconnects 0, lost 0; last
// error: …" (the counts that are not zero beyond requests, and the last error if any).
std::string stats_line(const nlohmann::ordered_json& stats);

}  // namespace gyrocal::session
