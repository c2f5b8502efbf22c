#include "gyrocal/drivers/can/can_sync_trigger.hpp"

namespace gyrocal::drivers {

CanSyncTrigger::CanSyncTrigger(std::string name, Clock& clock, protocol::GyroCanLayout layout,
                               CarrierFactory carrier)
    : TriggerTimer(std::move(name)), clock_(clock), layout_(layout), factory_(std::move(carrier)) {}

CanSyncTrigger::~CanSyncTrigger() {
    disconnect();
}

Result<void> CanSyncTrigger::do_connect() {
    carrier_.reset();
    auto carrier = factory_();
    if (!carrier) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return Error{carrier.error().code, name() + ": " + carrier.error().message};
    }
    carrier_ = std::move(carrier).value();
    if (connected_before_) {
        update_stats([](DeviceStats& s) { ++s.reconnects; });
    }
    connected_before_ = true;
    return {};
}

void CanSyncTrigger::do_disconnect() {
    carrier_.reset();
}

Result<TriggerEvent> CanSyncTrigger::do_fire(std::uint32_t id) {
    if (!carrier_) {
        return make_error(Errc::io, name() + ": no carrier (not connected)");
    }
    // A socket carrier of the simulator hears the whole bus: drop what queued since the last
    // trigger (this device reads nothing), so the queue never fills. SocketCAN filters it all.
    for (std::size_t i = 0; i < 4096; ++i) {
        auto r = carrier_->receive(std::chrono::milliseconds{0});
        if (r && !r.value()) {
            break;
        }
        if (!r && r.error().code == Errc::io) {
            update_stats([](DeviceStats& s) { ++s.errors; });
            return fail(Error{Errc::io, name() + ": " + r.error().message});
        }
    }
    const TriggerEvent event{id, clock_.now()};
    update_stats([](DeviceStats& s) { ++s.requests; });
    if (auto r = carrier_->send(
            protocol::encode_sync(layout_, static_cast<std::uint16_t>(id & 0xFFFFU)));
        !r) {
        update_stats([](DeviceStats& s) { ++s.errors; });
        return fail(Error{Errc::io, name() + ": " + r.error().message});
    }
    return event;
}

}  // namespace gyrocal::drivers
