// The gyrocal-modbus plugin: `modbus-turntable` and `modbus-env`. No exception leaves it
// (guarded_create); parameter problems go to the caller's DiagnosticSink at file:line:column.

#include "gyrocal/api/plugin.hpp"

#include <memory>

#include "gyrocal/drivers/modbus/modbus_env.hpp"
#include "gyrocal/drivers/modbus/modbus_params.hpp"
#include "gyrocal/drivers/modbus/modbus_turntable.hpp"

namespace {

using namespace gyrocal;
using namespace gyrocal::drivers;

Device* create_turntable(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        auto config = modbus::parse_turntable_config(a, s);
        if (!config) {
            return nullptr;
        }
        return std::make_unique<modbus::ModbusTurntable>(a.instance, std::move(*config),
                                                         *a.host->clock, a.host->logger(a.instance))
            .release();
    });
}

Device* create_environment(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        auto config = modbus::parse_environment_config(a, s);
        if (!config) {
            return nullptr;
        }
        return std::make_unique<modbus::ModbusEnvironmentSensor>(
                   a.instance, std::move(*config), *a.host->clock, a.host->logger(a.instance))
            .release();
    });
}

const gyrocal_factory_v1 kFactories[] = {
    {"modbus-turntable", static_cast<int>(DeviceKind::turntable),
     "turntable controller over Modbus TCP or RTU, registers from a YAML map",
     modbus::kTurntableParameters, &create_turntable},
    {"modbus-env", static_cast<int>(DeviceKind::environment),
     "temperature and humidity sensor over Modbus RTU or TCP, registers from a YAML map",
     modbus::kEnvironmentParameters, &create_environment},
};

const gyrocal_plugin_v1 kPlugin = {kPluginAbiVersion, kPluginAbiStamp, "gyrocal-modbus",
                                   sizeof kFactories / sizeof kFactories[0], kFactories};

}  // namespace

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &kPlugin;
}
