// The `sim` plugin (gyrocal-sim.so): factories for the in-process simulated devices. The first
// sim device of a station builds the SimStation from the station document's sim: section
// (parsed by sim/config, the parser gyrocal-sim uses too); the others share it. It links the
// physics and that parser only, never the protocol servers or libmodbus.

#include "gyrocal/api/plugin.hpp"

#include <memory>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/sim/devices/sim_devices.hpp"
#include "gyrocal/sim/sim_config.hpp"

namespace gyrocal::sim::devices {
namespace {

using drivers::Device;
using drivers::DeviceKind;
using drivers::FactoryArgs;
using drivers::guarded_create;
using drivers::kPluginAbiStamp;
using drivers::kPluginAbiVersion;

constexpr const char* kSharedStation = "sim.station";

std::shared_ptr<SimStation> shared_station(const FactoryArgs& args) {
    auto& slot = args.host->shared[kSharedStation];
    if (!slot) {
        if (args.host->clock == nullptr) {
            throw std::invalid_argument("the sim devices need the station's clock");
        }
        // The station as the host parsed it (a session's is its journal snapshot), not the file.
        const auto config = parse_sim_config(args.host->station, args.file, args.host->config_dir);
        auto station = std::make_shared<SimStation>(config.params, *args.host->clock);
        schedule_faults(*station, config.faults);
        slot = station;
    }
    return std::static_pointer_cast<SimStation>(slot);
}

// The sim devices take no parameters beyond `type` (and the DAQ's poll interval).
YamlMapReader params(const FactoryArgs& args, DiagnosticSink& sink) {
    YamlMapReader r(args.params, args.instance + ".driver", args.file, sink);
    r.skip("type");
    return r;
}

Device* create_turntable(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs& args, DiagnosticSink& s) -> Device* {
        const std::size_t before = s.size();
        YamlMapReader r = params(args, s);
        const auto latch = drivers::read_latch_mode(r);
        r.reject_unknown();
        if (s.size() != before) {  // the sink may hold other devices' problems
            return nullptr;
        }
        return new SimTurntable(args.instance, shared_station(args), latch);
    });
}

Device* create_gyro(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs& args, DiagnosticSink& s) -> Device* {
        const std::size_t before = s.size();
        YamlMapReader r = params(args, s);
        const double poll_ms = r.number("poll_interval_ms", 0.1, 10000.0).value_or(5.0);
        r.reject_unknown();
        if (s.size() != before) {  // the sink may hold other devices' problems
            return nullptr;
        }
        return new SimGyroDaq(args.instance, shared_station(args), Seconds{poll_ms / 1000.0});
    });
}

Device* create_trigger(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs& args, DiagnosticSink& s) -> Device* {
        const std::size_t before = s.size();
        YamlMapReader r = params(args, s);
        r.reject_unknown();
        if (s.size() != before) {  // the sink may hold other devices' problems
            return nullptr;
        }
        return new SimTrigger(args.instance, shared_station(args));
    });
}

Device* create_environment(const FactoryArgs* a, DiagnosticSink* sink) {
    return guarded_create(a, sink, [](const FactoryArgs& args, DiagnosticSink& s) -> Device* {
        const std::size_t before = s.size();
        YamlMapReader r = params(args, s);
        r.reject_unknown();
        if (s.size() != before) {  // the sink may hold other devices' problems
            return nullptr;
        }
        return new SimEnvironment(args.instance, shared_station(args));
    });
}

constexpr gyrocal_factory_v1 kFactories[] = {
    {"sim-turntable", static_cast<int>(DeviceKind::turntable),
     "the simulated turntable, in-process (the station file's sim: section)", "(none)",
     &create_turntable},
    {"sim-gyro", static_cast<int>(DeviceKind::gyro), "the simulated gyro and its DAQ, in-process",
     "poll_interval_ms: station time between checks for a latched sample (5)", &create_gyro},
    {"sim-trigger", static_cast<int>(DeviceKind::trigger),
     "the simulated trigger line: latches the DAQ and the table at once", "(none)",
     &create_trigger},
    {"sim-environment", static_cast<int>(DeviceKind::environment),
     "the simulated laboratory's temperature and humidity", "(none)", &create_environment},
};

constexpr gyrocal_plugin_v1 kPlugin = {kPluginAbiVersion, kPluginAbiStamp, "sim",
                                       std::size(kFactories), kFactories};

}  // namespace
}  // namespace gyrocal::sim::devices

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &gyrocal::sim::devices::kPlugin;
}
