#pragma once
// The daemon's station probe (docs/station.md "Station file"): at start-up every station file of the
// `stations:` folder is checked whole and its drivers connected once through the one device
// lifecycle (runner::bring_up), then let go: a session connects its own. On the event loop,
// before the socket listens.

#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::daemon {

struct StationInfo {
    std::string name;  // the file's stem
    std::filesystem::path file;
    bool online = false;
    std::string reason;  // why not online
    // The probe's outcome: the station checked whole, or every problem with it.
    std::optional<station::Station> parsed;
    std::vector<Diagnostic> errors;
};

// The station files of a `stations:` folder: its regular *.yaml files, sorted by name (a
// station's name is its file's stem).
std::vector<std::filesystem::path> list_station_files(const std::filesystem::path& dir,
                                                      std::error_code& ec);

// One station file: parsed and checked with its devices made through the plugins, connected
// (online) or not with the device lifecycle's failure as the reason ("io: turntable: connect:
// …"), or the file's problems. Logs the outcome under the station's name.
StationInfo probe_station(const std::filesystem::path& file, drivers::PluginRegistry& registry);

}  // namespace gyrocal::daemon
