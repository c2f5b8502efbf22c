#include "gyrocal/api/host_trigger.hpp"

namespace gyrocal::drivers {

// The medium is the targets themselves: TriggerTimer::fire() calls them.
Result<TriggerEvent> HostTrigger::do_fire(std::uint32_t id) {
    return TriggerEvent{id, clock_.now()};
}

}  // namespace gyrocal::drivers
