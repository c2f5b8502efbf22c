#pragma once
// The trigger (DESIGN "Devices", docs/devices.md "Trigger contract"): fires one trigger or a train
// at a period; each has an id (1…65535, then 1 again: the CAN and serial links carry 16 bits) and a
// timestamp, and reaches the DAQ over its medium (a serial modem-line pulse, a CAN SYNC frame)
// or, for a host timer, through the DAQ's software trigger. Whatever the medium, a fire then
// calls every attached target in order: the devices the medium does not reach (the DAQ under
// a host timer, a table whose latch is requested by command). The station attaches them
// (wire_triggers, station_devices.hpp). Lifecycle and threading as Device; a train is paced
// on the station clock by the calling thread, so it runs in virtual time too.

#include <cstdint>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/units.hpp"

namespace gyrocal::drivers {

struct TriggerEvent {
    std::uint32_t id = 0;
    Clock::time_point t;
};

// Something a host-timer trigger reaches in software (a DAQ, a table's latch).
class TriggerTarget {
  public:
    virtual ~TriggerTarget() = default;
    virtual Result<void> on_trigger(std::uint32_t id) = 0;
};

class TriggerTimer : public Device {
  public:
    explicit TriggerTimer(std::string name) : Device(DeviceKind::trigger, std::move(name)) {}

    Result<TriggerEvent> fire();
    // `count` triggers, `period` apart on the station clock.
    Result<std::vector<TriggerEvent>> fire_train(std::size_t count, Seconds period);
    // Targets a fire calls after its medium, in the order attached.
    void attach(TriggerTarget& target) { targets_.push_back(&target); }
    void detach_all() { targets_.clear(); }
    // Whether the medium itself reaches the DAQ (a wire, a bus); a host timer's does not.
    virtual bool reaches_daq() const { return true; }

  protected:
    // Fires the medium under `id`; fire() then calls the targets.
    virtual Result<TriggerEvent> do_fire(std::uint32_t id) = 0;
    virtual Clock& clock() = 0;

  private:
    std::uint32_t next_id_ = 1;
    std::vector<TriggerTarget*> targets_;
};

}  // namespace gyrocal::drivers
