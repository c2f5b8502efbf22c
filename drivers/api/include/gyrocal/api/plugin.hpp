#pragma once
// The driver plugin ABI. A plugin is a shared library exporting one C entry point,
//
//   extern "C" const gyrocal_plugin_v1* gyrocal_plugin_entry(void);
//
// which returns its ABI version, its ABI stamp and its factories by type name
// ("modbus-turntable", …). The host (PluginRegistry) checks the version and the stamp before
// touching anything else. Factories receive
// their parameters as a YAML node with the file they came from, so a plugin reports its own
// parameter errors at file:line:column. Devices are C++ objects shared across the boundary
// (host and plugins are built together, against this header, with one compiler); no exception
// may cross it: every factory catches and reports (GYROCAL_PLUGIN_FACTORY does it for you).
// A plugin writes nothing to the standard streams: each device logs through the logger the
// host lends it (HostContext::logger), under its role's name.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "gyrocal/api/abi_stamp.hpp"
#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/device_log.hpp"
#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal::drivers {

// 2: HostContext carries the station document (a plugin no longer reads the station file).
// 3: HostContext carries the host's log and its rate limit (two members more, so its layout
//    changed) and lends each device a named logger: a plugin no longer writes to stderr.
// 4: DeviceStats carries the device's last error (a std::string member: its layout changed).
// 5: gyrocal_plugin_v1 carries the ABI stamp. From here on the version changes only with the
//    layout of gyrocal_plugin_v1's first two members, which the host reads before the stamp.
inline constexpr std::uint32_t kPluginAbiVersion = 5;
// The SHA-256 of the interface headers (these and the base headers they include), the
// toolchain and yaml-cpp's and spdlog's versions, computed at build time
// (cmake/GyrocalAbiStamp.cmake): a plugin and its host agree on it only when built against
// the same headers, so no one has to remember to bump anything (issue 29 item 4).
inline constexpr const char* kPluginAbiStamp = GYROCAL_ABI_STAMP;

// What the host lends every device of a station.
struct HostContext {
    Clock* clock = nullptr;
    std::filesystem::path config_dir;  // relative paths in parameters resolve against it
    // Objects shared by the devices of one station, by key: e.g. the in-process simulator
    // that the sim turntable and the sim gyro both drive.
    std::map<std::string, std::shared_ptr<void>> shared;
    // The whole station document, parsed once by the host (the file may have changed since,
    // and a session runs from its journal's snapshot): a plugin that needs a section beyond
    // its own driver: mapping (the sim plugin: sim:) reads it here, never from the file.
    YAML::Node station;
    // The host's log (the daemon's, `gyrocal run`'s stderr); null: the devices' lines go
    // nowhere. Its sinks, level and name are what logger() hands on; log_limit bounds each
    // device's lines.
    std::shared_ptr<spdlog::logger> log;
    LogRateLimit log_limit;

    // The logger for the device `name` (its role in the station: "turntable", FactoryArgs::
    // instance): make_device_logger(log, name, log_limit, *clock), so its lines read
    // "<log's name>.turntable" and are rate-limited on the station clock. A factory calls it
    // and hands the logger to its device; the device keeps it for its life.
    std::shared_ptr<spdlog::logger> logger(std::string_view name) const;
};

struct FactoryArgs {
    std::string instance;  // the device's role in the station: "turntable", "gyro", …
    YAML::Node params;     // the driver: mapping, `type` included
    std::string file;      // where params came from
    HostContext* host = nullptr;
};

}  // namespace gyrocal::drivers

extern "C" {

struct gyrocal_factory_v1 {
    const char* type;         // "modbus-turntable"
    int kind;                 // a gyrocal::drivers::DeviceKind
    const char* description;  // one line
    const char* parameters;   // the parameters, one per line: "name: meaning (default)"
    // A new device, or nullptr with every problem added to *sink. Must not throw.
    gyrocal::drivers::Device* (*create)(const gyrocal::drivers::FactoryArgs* args,
                                        gyrocal::DiagnosticSink* sink);
};

struct gyrocal_plugin_v1 {
    std::uint32_t abi_version;  // kPluginAbiVersion
    const char* abi_stamp;      // kPluginAbiStamp, as the plugin was compiled
    const char* name;           // the plugin's name, for messages
    std::size_t factory_count;
    const gyrocal_factory_v1* factories;
};

using gyrocal_plugin_entry_fn = const gyrocal_plugin_v1* (*)();
}

// Plugins are built with hidden visibility; the entry point alone is exported:
//   GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() { return &kPlugin; }
#define GYROCAL_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))

namespace gyrocal::drivers {

// Wraps a factory body so that no exception leaves the plugin: InputError diagnostics are
// passed on, anything else becomes one diagnostic naming the instance.
template <class F>
Device* guarded_create(const FactoryArgs* args, DiagnosticSink* sink, F&& body) noexcept {
    try {
        return body(*args, *sink);
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            sink->add(d.where, d.field, d.message);
        }
    } catch (const std::exception& e) {
        sink->add({args->file, 0, 0}, args->instance + ".driver", e.what());
    } catch (...) {
        sink->add({args->file, 0, 0}, args->instance + ".driver", "unknown failure in a factory");
    }
    return nullptr;
}

}  // namespace gyrocal::drivers
