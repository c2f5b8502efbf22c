#include "gyrocal/daemon/station_probe.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/runner/device_lifecycle.hpp"

namespace gyrocal::daemon {

std::vector<std::filesystem::path> list_station_files(const std::filesystem::path& dir,
                                                      std::error_code& ec) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".yaml") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

StationInfo probe_station(const std::filesystem::path& file, drivers::PluginRegistry& registry) {
    StationInfo st{file.stem().string(), std::filesystem::absolute(file), false, "", {}, {}};
    try {
        // The checker behind `start` and `--check`: the file read once, checked whole, its
        // devices made through the plugins.
        station::Station parsed = station::load_station(st.file, &registry);
        RealClock real;  // a probe moves nothing: connect and let go
        VirtualClock simulated;
        Clock& clock =
            parsed.simulated ? static_cast<Clock&>(simulated) : static_cast<Clock&>(real);
        drivers::StationDevices devices =
            station::make_devices(parsed, registry, clock, station_log(st.name));
        runner::LifecyclePolicy probe;
        probe.activate = false;
        const auto failed = runner::bring_up(devices.all(), probe, &clock);
        st.online = !failed;
        if (failed) {
            st.reason = failed->error().describe();
        }
        runner::let_go(devices.all());
        st.parsed = std::move(parsed);
    } catch (const InputError& e) {
        st.errors = e.diagnostics();
        st.reason = e.summary();
    }
    if (st.online) {
        spdlog::info("station {}: {}: drivers connected", st.name, st.file.string());
    } else {
        spdlog::error("station {}: {}: not available: {}", st.name, st.file.string(), st.reason);
    }
    return st;
}

}  // namespace gyrocal::daemon
