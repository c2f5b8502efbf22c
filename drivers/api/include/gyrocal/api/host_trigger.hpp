#pragma once
// `host-trigger`: a TriggerTimer whose medium is software: a fire is its attached
// TriggerTargets (TriggerTimer::attach), the DAQ's software trigger and a table's latch
// request, called one after another; the event's timestamp is the station time before the
// first. A target that fails does not stop the others, and fire() returns the first failure
// (counted in stats.errors). With no target attached a fire is still an event. A station file
// without a trigger gets one of these from the host (wire_triggers).
//
// Lifecycle (Device): there is no link; connect() and activate() always succeed. Ids come
// from TriggerTimer (1, 2, …); trains are paced on the station clock by the calling thread,
// which is also the thread the targets are called on.

#include <string>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/trigger_timer.hpp"

namespace gyrocal::drivers {

class HostTrigger final : public TriggerTimer {
  public:
    HostTrigger(std::string name, Clock& clock) : TriggerTimer(std::move(name)), clock_(clock) {}
    ~HostTrigger() override { disconnect(); }

    bool reaches_daq() const override { return false; }

  protected:
    Result<void> do_connect() override { return {}; }
    void do_disconnect() override {}
    Result<TriggerEvent> do_fire(std::uint32_t id) override;
    Clock& clock() override { return clock_; }

  private:
    Clock& clock_;
};

}  // namespace gyrocal::drivers
