#pragma once
// `gyrocal preflight STATION PROCEDURE` and the check gyrocald makes before `start` (issue 24
// item 5; docs/operating.md "Before a night"): the measurements gathered, then checks.hpp's
// rules applied to them, in the order the operator reads them: the planned end, the
// standards until it, the disk, the clock, the devices, the environment now and over the soak.
//
// Threads: whoever owns the station's devices for the while (the CLI's main thread, gyrocald's
// compile worker while no session holds the station); it connects the devices and lets them go.

#include <spdlog/fwd.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/engine/plan.hpp"
#include "gyrocal/preflight/checks.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::preflight {

// The clock's synchronisation (a small interface so that tests, which cannot change the clock,
// name a double): GYROCAL_TIME_SYNC_FILE, when set, names a file holding what
// `timedatectl show -p NTPSynchronized` would print; else that command is asked
// (systemd-timesyncd or chrony behind it); else adjtimex(2)'s STA_UNSYNC bit.
ClockStatus read_clock_status();

// Free bytes for an unprivileged writer in the file system of `dir` (statvfs f_bavail ×
// f_frsize), or nothing with `why`. A folder not made yet is checked at its nearest parent.
std::optional<std::uint64_t> free_bytes(const std::filesystem::path& dir, std::string& why);

// Brings the station's devices up (connect, as the daemon's probe does), asks each its state
// (the turntable's status, the gyro to stop any stream, the environment sensor's reading) and
// lets them go. The line, and the environment's reading when the sensor answered.
struct DeviceCheck {
    CheckLine line;
    std::optional<EnvironmentSample> environment;
    bool has_sensor = false;
};
DeviceCheck check_devices(const station::Station& station, drivers::PluginRegistry& registry,
                          std::shared_ptr<spdlog::logger> log, double now_unix_s);

struct PreflightInputs {
    const station::Station& station;
    drivers::PluginRegistry& registry;
    const engine::Plan& plan;
    std::filesystem::path data_dir;  // where the journal, the raw data and the documents go
    std::string data_what;           // "the journal's folder", "the output folder"
    // The station's environment history, oldest first; null when none is kept here (no daemon).
    const std::vector<EnvironmentSample>* history = nullptr;
    std::shared_ptr<spdlog::logger> log;
};

Report run_preflight(const PreflightInputs& inputs, double now_unix_s);

// The Unix time now (the system clock).
double unix_now();

}  // namespace gyrocal::preflight
