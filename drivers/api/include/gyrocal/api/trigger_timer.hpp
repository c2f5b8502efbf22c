#pragma once
// The trigger (DESIGN "Devices"): fires one trigger or a train at a period; each has an id and
// a timestamp, and reaches the DAQ (and the table, where it latches its position) over its
// medium: a host timer calling the devices' software triggers, a serial modem-line pulse, a
// CAN SYNC frame. Lifecycle and threading as Device; a train is paced on the station clock by
// the calling thread, so it runs in virtual time too.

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
    // Targets a host-timer trigger calls; other media ignore them (their wire reaches the DAQ).
    void attach(TriggerTarget& target) { targets_.push_back(&target); }

  protected:
    virtual Result<TriggerEvent> do_fire(std::uint32_t id) = 0;
    virtual Clock& clock() = 0;
    const std::vector<TriggerTarget*>& targets() const { return targets_; }

  private:
    std::uint32_t next_id_ = 1;
    std::vector<TriggerTarget*> targets_;
};

}  // namespace gyrocal::drivers
