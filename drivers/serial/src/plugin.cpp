// The gyrocal-serial plugin: serial-turntable, serial-gyro and modem-trigger.

#include "gyrocal/api/plugin.hpp"

#include "gyrocal/drivers/serial/config.hpp"
#include "gyrocal/drivers/serial/framed_gyro.hpp"
#include "gyrocal/drivers/serial/line_turntable.hpp"
#include "gyrocal/drivers/serial/modem_trigger.hpp"

namespace gyrocal::drivers::serial {

namespace {

std::string prefix_of(const FactoryArgs& args) {
    return args.instance + ".driver";
}

// The station clock every device waits on; a host without one is a programming error that
// still must not cross the plugin boundary as an exception.
Clock* clock_of(const FactoryArgs& args, DiagnosticSink& sink) {
    if (args.host == nullptr || args.host->clock == nullptr) {
        sink.add({args.file, 0, 0}, prefix_of(args), "the host gave no station clock");
        return nullptr;
    }
    return args.host->clock;
}

Device* create_turntable(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        auto params = read_turntable_params(a.params, prefix_of(a), a.file, s);
        Clock* clock = clock_of(a, s);
        if (!params || clock == nullptr) {
            return nullptr;
        }
        return std::make_unique<LineTurntable>(a.instance, *params, *clock,
                                               a.host->logger(a.instance))
            .release();
    });
}

Device* create_gyro(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        auto params = read_gyro_params(a.params, prefix_of(a), a.file, s);
        Clock* clock = clock_of(a, s);
        if (!params || clock == nullptr) {
            return nullptr;
        }
        return std::make_unique<FramedGyro>(a.instance, *params, *clock).release();
    });
}

Device* create_modem_trigger(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        auto params = read_modem_trigger_params(a.params, prefix_of(a), a.file, s);
        Clock* clock = clock_of(a, s);
        if (!params || clock == nullptr) {
            return nullptr;
        }
        return std::make_unique<ModemTrigger>(a.instance, *params, *clock).release();
    });
}

const gyrocal_factory_v1 kFactories[] = {
    {"serial-turntable", static_cast<int>(DeviceKind::turntable),
     "turntable controller on the ASCII line protocol over a serial port", kTurntableParameters,
     &create_turntable},
    {"serial-gyro", static_cast<int>(DeviceKind::gyro),
     "gyro DAQ on the framed serial protocol (A5 5A, CRC-16/CCITT)", kGyroParameters, &create_gyro},
    {"modem-trigger", static_cast<int>(DeviceKind::trigger),
     "trigger pulse on a serial port's RTS or DTR line", kModemTriggerParameters,
     &create_modem_trigger},
};

const gyrocal_plugin_v1 kPlugin{kPluginAbiVersion, kPluginAbiStamp, "gyrocal-serial",
                                sizeof kFactories / sizeof kFactories[0], kFactories};

}  // namespace

}  // namespace gyrocal::drivers::serial

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &gyrocal::drivers::serial::kPlugin;
}
