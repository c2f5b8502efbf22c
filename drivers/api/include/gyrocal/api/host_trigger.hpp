#pragma once
// `host-trigger`: a TriggerTimer that fires in software, by calling its attached
// TriggerTargets (TriggerTimer::attach): a DAQ's software trigger, a table's latch. The
// targets are reached one after another at the same station time, the event's timestamp; a
// target that fails does not stop the others, and fire() returns the first failure (counted in
// stats.errors). With no target attached a fire is still an event (a timestamp on record).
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

  protected:
    Result<void> do_connect() override { return {}; }
    void do_disconnect() override {}
    Result<TriggerEvent> do_fire(std::uint32_t id) override;
    Clock& clock() override { return clock_; }

  private:
    Clock& clock_;
};

}  // namespace gyrocal::drivers
