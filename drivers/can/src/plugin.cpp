// gyrocal-can.so: the gyro DAQ on CAN (`socketcan-gyro`) and the CAN SYNC trigger
// (`can-sync-trigger`).

#include "gyrocal/api/plugin.hpp"

#include <memory>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/drivers/can/can_sync_trigger.hpp"
#include "gyrocal/drivers/can/socketcan_gyro.hpp"

namespace gyrocal::drivers {
namespace {

bool has_clock(const FactoryArgs& args, DiagnosticSink& sink) {
    if (args.host == nullptr || args.host->clock == nullptr) {
        sink.add({args.file, 0, 0}, args.instance + ".driver", "the host lends no station clock");
        return false;
    }
    return true;
}

Device* create_gyro(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        if (!has_clock(a, s)) {
            return nullptr;
        }
        const std::size_t before = s.size();
        YamlMapReader reader(a.params, a.instance + ".driver", a.file, s);
        reader.skip("type");
        const CarrierOptions carrier = read_carrier_options(reader, a.host->config_dir);
        CanGyroOptions options;
        options.layout = read_can_layout(reader, a.host->config_dir, s);
        if (const auto v = reader.integer("timeout_ms", 1, 600'000)) {
            options.timeout = Seconds{static_cast<double>(*v) / 1000.0};
        }
        if (const auto v = reader.integer("poll_interval_ms", 1, 10'000)) {
            options.poll_interval = Seconds{static_cast<double>(*v) / 1000.0};
        }
        reader.reject_unknown();
        if (s.size() != before) {
            return nullptr;
        }
        const protocol::GyroCanLayout& l = options.layout;
        auto factory = make_carrier_factory(
            carrier, {l.sample_id, l.angle_id, l.reply_id, l.heartbeat_id}, true);
        return std::make_unique<SocketCanGyro>(a.instance, *a.host->clock, options,
                                               std::move(factory), a.host->logger(a.instance))
            .release();
    });
}

Device* create_sync_trigger(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        if (!has_clock(a, s)) {
            return nullptr;
        }
        const std::size_t before = s.size();
        YamlMapReader reader(a.params, a.instance + ".driver", a.file, s);
        reader.skip("type");
        const CarrierOptions carrier = read_carrier_options(reader, a.host->config_dir);
        const protocol::GyroCanLayout layout = read_can_layout(reader, a.host->config_dir, s);
        reader.reject_unknown();
        if (s.size() != before) {
            return nullptr;
        }
        // It only sends: SocketCAN delivers it nothing.
        return std::make_unique<CanSyncTrigger>(a.instance, *a.host->clock, layout,
                                                make_carrier_factory(carrier, {}, false))
            .release();
    });
}

constexpr const char* kCarrierParameters =
    "carrier: socketcan or unix (socketcan)\n"
    "interface: the SocketCAN interface (can0)\n"
    "path: the unix carrier's socket, relative to the config (required for unix)\n"
    "layout: the CAN layout file, relative to the config (the default layout)\n";

const std::string kGyroParameters = std::string{kCarrierParameters} +
                                    "timeout_ms: a command's reply and the zero's baseline (500)\n"
                                    "poll_interval_ms: the station-clock step of a wait (10)";

const gyrocal_factory_v1 kFactories[] = {
    {"socketcan-gyro", static_cast<int>(DeviceKind::gyro),
     "gyro DAQ on CAN: latched and streamed samples, zero, lost-frame and bus-off detection",
     kGyroParameters.c_str(), &create_gyro},
    {"can-sync-trigger", static_cast<int>(DeviceKind::trigger),
     "trigger as a CAN SYNC frame carrying the trigger id", kCarrierParameters,
     &create_sync_trigger},
};

const gyrocal_plugin_v1 kPlugin{kPluginAbiVersion, kPluginAbiStamp, "gyrocal-can",
                                std::size(kFactories), kFactories};

}  // namespace
}  // namespace gyrocal::drivers

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &gyrocal::drivers::kPlugin;
}
