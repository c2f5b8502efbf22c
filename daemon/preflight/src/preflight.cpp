#include "gyrocal/preflight/preflight.hpp"

#include <sys/statvfs.h>
#include <sys/timex.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/runner/device_lifecycle.hpp"

namespace gyrocal::preflight {

double unix_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

ClockStatus read_clock_status() {
    if (const char* file = std::getenv("GYROCAL_TIME_SYNC_FILE"); file != nullptr && *file) {
        ClockStatus s{std::nullopt, std::string{"GYROCAL_TIME_SYNC_FILE "} + file, ""};
        std::ifstream in(file);
        if (!in) {
            s.detail = "cannot be read";
            return s;
        }
        std::ostringstream text;
        text << in.rdbuf();
        s.synchronised = parse_ntp_synchronized(text.str());
        if (!s.synchronised) {
            s.detail = "neither NTPSynchronized=yes nor =no";
        }
        return s;
    }
    // systemd-timesyncd or chrony: timedatectl asks timedated, which knows either.
    if (FILE* p = ::popen("timedatectl show -p NTPSynchronized 2>/dev/null", "r")) {
        std::string text;
        char buf[128];
        while (std::fgets(buf, sizeof buf, p) != nullptr) {
            text += buf;
        }
        const int rc = ::pclose(p);
        if (rc == 0) {
            if (const auto v = parse_ntp_synchronized(text)) {
                return {v, "timedatectl show -p NTPSynchronized", ""};
            }
        }
    }
    // No timedated (a container, a minimal system): the kernel's own state, which chronyd and
    // ntpd keep too.
    struct timex tx {};
    const int state = ::adjtimex(&tx);
    if (state == -1) {
        return {std::nullopt, "adjtimex", "the call failed"};
    }
    return {(tx.status & STA_UNSYNC) == 0 && state != TIME_ERROR, "adjtimex STA_UNSYNC", ""};
}

std::optional<std::uint64_t> free_bytes(const std::filesystem::path& dir, std::string& why) {
    std::filesystem::path at = dir.empty() ? std::filesystem::path{"."} : dir;
    std::error_code ec;
    while (!std::filesystem::exists(at, ec) && at.has_parent_path() && at != at.parent_path()) {
        at = at.parent_path();
    }
    struct statvfs fs {};
    if (::statvfs(at.c_str(), &fs) != 0) {
        why = at.string() + ": statvfs failed";
        return std::nullopt;
    }
    return static_cast<std::uint64_t>(fs.f_bavail) * static_cast<std::uint64_t>(fs.f_frsize);
}

DeviceCheck check_devices(const station::Station& st, drivers::PluginRegistry& registry,
                          std::shared_ptr<spdlog::logger> log, double now_unix_s) {
    DeviceCheck out{{"devices", Outcome::ok, ""}, std::nullopt, false};
    RealClock real;
    VirtualClock simulated;
    Clock& clock = st.simulated ? static_cast<Clock&>(simulated) : static_cast<Clock&>(real);
    drivers::StationDevices devices;
    try {
        devices = station::make_devices(st, registry, clock, std::move(log));
    } catch (const InputError& e) {
        out.line = {"devices", Outcome::fail, "cannot be made: " + e.summary()};
        return out;
    }
    out.has_sensor = devices.environment != nullptr;
    runner::LifecyclePolicy policy;
    policy.activate = false;  // connect and ask; nothing moves
    if (const auto failed = runner::bring_up(devices.all(), policy, &clock)) {
        runner::let_go(devices.all());
        out.line = {"devices", Outcome::fail,
                    failed->error().describe() + " (the device does not answer)"};
        return out;
    }
    std::string problem;
    if (auto s = devices.turntable->status(); !s) {
        problem = "turntable: status: " + s.error().describe();
    } else if (s.value().fault || s.value().estop) {
        problem = "turntable reports " +
                  std::string{s.value().estop ? "its emergency stop" : "a fault"} + " (code " +
                  std::to_string(s.value().fault_code) + ")";
    }
    if (problem.empty()) {
        if (auto r = devices.gyro->stop_stream(); !r) {
            problem = "gyro: " + r.error().describe();
        }
    }
    if (problem.empty() && devices.environment) {
        if (auto r = devices.environment->read(); !r) {
            problem = "environment: read: " + r.error().describe();
        } else {
            out.environment =
                EnvironmentSample{now_unix_s, r.value().temperature_c, r.value().humidity_pct};
        }
    }
    std::string names;
    for (const auto* d : devices.all()) {
        names += (names.empty() ? "" : ", ") + d->name();
    }
    runner::let_go(devices.all());
    if (!problem.empty()) {
        out.line = {"devices", Outcome::fail, problem};
    } else {
        out.line.reason = names + " answer; none reports a fault";
    }
    return out;
}

Report run_preflight(const PreflightInputs& in, double now_unix_s) {
    Report report;
    const double estimate_s = engine::estimate_duration(in.plan, in.station.limits);
    report.lines.push_back(check_planned_end(now_unix_s, estimate_s));
    report.lines.push_back(
        check_standards(in.station.standards, utc_date(now_unix_s + estimate_s)));
    std::string why;
    if (const auto free = free_bytes(in.data_dir, why)) {
        report.lines.push_back(check_disk(in.data_what + " " + in.data_dir.string(), *free,
                                          static_cast<std::uint64_t>(in.plan.readings)));
    } else {
        report.lines.push_back({"disk", Outcome::fail, why});
    }
    report.lines.push_back(check_clock(read_clock_status()));
    DeviceCheck devices = check_devices(in.station, in.registry, in.log, now_unix_s);
    report.lines.push_back(devices.line);
    if (devices.line.outcome == Outcome::fail && devices.has_sensor && !devices.environment) {
        report.lines.push_back(
            {"environment", Outcome::fail, "not read: the devices did not all answer"});
    } else {
        report.lines.push_back(check_environment_now(devices.environment));
    }
    if (!devices.has_sensor) {
        report.lines.push_back(
            {"soak", Outcome::fail,
             "the station has no environment sensor: clause 6.2's 4 h soak cannot be shown "
             "(--override to start anyway)"});
    } else {
        report.lines.push_back(
            check_soak(in.history ? *in.history : std::vector<EnvironmentSample>{}, now_unix_s,
                       in.history != nullptr));
    }
    return report;
}

}  // namespace gyrocal::preflight
