#include "gyrocal/drivers/trigger/host_trigger.hpp"

#include <optional>

namespace gyrocal::drivers {

Result<TriggerEvent> HostTrigger::do_fire(std::uint32_t id) {
    const TriggerEvent event{id, clock_.now()};
    std::optional<Error> first_failure;
    for (TriggerTarget* target : targets()) {
        update_stats([](DeviceStats& s) { ++s.requests; });
        if (auto r = target->on_trigger(id); !r) {
            update_stats([](DeviceStats& s) { ++s.errors; });
            if (!first_failure) {
                first_failure = Error{r.error().code, name() + ": trigger " + std::to_string(id) +
                                                          ": " + r.error().message};
            }
        }
    }
    if (first_failure) {
        return *first_failure;
    }
    return event;
}

}  // namespace gyrocal::drivers
