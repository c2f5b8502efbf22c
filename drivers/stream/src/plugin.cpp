// The gyrocal-stream plugin: stream-turntable, any ASCII turntable controller described by a
// protocol file (gyrocal-protocol(5)).

#include "gyrocal/api/plugin.hpp"

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/drivers/stream/stream_turntable.hpp"

namespace gyrocal::drivers::stream {

namespace {

Device* create_turntable(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        const std::string prefix = a.instance + ".driver";
        auto params = read_stream_params(a.params, prefix, a.file, s);
        if (a.host == nullptr || a.host->clock == nullptr) {
            s.add({a.file, 0, 0}, prefix, "the host gave no station clock");
            return nullptr;
        }
        if (!params) {
            return nullptr;
        }
        // Parsed once, here; the device keeps the one value (STYLE "parsed once").
        std::optional<ProtocolFile> protocol;
        try {
            DiagnosticSink file_sink;
            protocol = parse_protocol(read_yaml_text(params->protocol_path), params->protocol_path,
                                      file_sink);
            for (const auto& d : file_sink.diagnostics()) {
                s.add(d.where, d.field, d.message);
            }
        } catch (const InputError& e) {
            for (const auto& d : e.diagnostics()) {
                s.add(d.where, prefix + ".protocol", d.message);
            }
        }
        if (!protocol) {
            return nullptr;
        }
        return std::make_unique<StreamTurntable>(a.instance, *params, std::move(*protocol),
                                                 *a.host->clock, a.host->logger(a.instance))
            .release();
    });
}

const gyrocal_factory_v1 kFactories[] = {
    {"stream-turntable", static_cast<int>(DeviceKind::turntable),
     "turntable controller on any ASCII protocol a protocol file describes (serial or TCP)",
     kStreamTurntableParameters, &create_turntable},
};

const gyrocal_plugin_v1 kPlugin{kPluginAbiVersion, kPluginAbiStamp, "gyrocal-stream",
                                sizeof kFactories / sizeof kFactories[0], kFactories};

}  // namespace

}  // namespace gyrocal::drivers::stream

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &gyrocal::drivers::stream::kPlugin;
}
