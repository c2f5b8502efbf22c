// gyrocal-trigger.so: the host-timer trigger (`host-trigger`).

#include "gyrocal/api/plugin.hpp"

#include <memory>

#include "gyrocal/api/host_trigger.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers {
namespace {

Device* create_host_trigger(const FactoryArgs* args, DiagnosticSink* sink) {
    return guarded_create(args, sink, [](const FactoryArgs& a, DiagnosticSink& s) -> Device* {
        if (a.host == nullptr || a.host->clock == nullptr) {
            s.add({a.file, 0, 0}, a.instance + ".driver", "the host lends no station clock");
            return nullptr;
        }
        const std::size_t before = s.size();
        YamlMapReader reader(a.params, a.instance + ".driver", a.file, s);
        reader.skip("type");
        reader.reject_unknown();  // it has no parameters: its targets are attached by the host
        if (s.size() != before) {
            return nullptr;
        }
        return std::make_unique<HostTrigger>(a.instance, *a.host->clock).release();
    });
}

const gyrocal_factory_v1 kFactories[] = {
    {"host-trigger", static_cast<int>(DeviceKind::trigger),
     "software trigger: calls the attached devices' software triggers, paced on the station "
     "clock",
     "(none: the station attaches its targets)", &create_host_trigger},
};

const gyrocal_plugin_v1 kPlugin{kPluginAbiVersion, kPluginAbiStamp, "gyrocal-trigger",
                                std::size(kFactories), kFactories};

}  // namespace
}  // namespace gyrocal::drivers

GYROCAL_PLUGIN_EXPORT const gyrocal_plugin_v1* gyrocal_plugin_entry() {
    return &gyrocal::drivers::kPlugin;
}
