#pragma once
// `can-sync-trigger`: a TriggerTimer whose trigger is a SYNC frame on the CAN bus
// (docs/protocols.md "Gyro DAQ on CAN": sync_id, trigger id u16 LE), on its own carrier connection.
// Every device on the bus that listens to SYNC latches at once: the gyro DAQ its sample, the table
// (where it listens) its position. The wire carries the low 16 bits of the trigger id.
//
// Lifecycle (Device): connect() opens the carrier; disconnect() closes it. A failed send is a
// lost link: the device goes to `fault` and connect() opens a fresh carrier. Ids come from
// TriggerTimer (1, 2, …); timestamps are the station clock's when the frame is sent. Threading
// as Device; trains are paced on the station clock by the calling thread.

#include <memory>
#include <string>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/drivers/can/can_carrier.hpp"

namespace gyrocal::drivers {

class CanSyncTrigger final : public TriggerTimer {
  public:
    CanSyncTrigger(std::string name, Clock& clock, protocol::GyroCanLayout layout,
                   CarrierFactory carrier);
    ~CanSyncTrigger() override;

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<TriggerEvent> do_fire(std::uint32_t id) override;
    Clock& clock() override { return clock_; }

  private:
    Clock& clock_;
    protocol::GyroCanLayout layout_;
    CarrierFactory factory_;
    std::unique_ptr<CanCarrier> carrier_;
    bool connected_before_ = false;
};

}  // namespace gyrocal::drivers
