#pragma once
// `modem-trigger`: a trigger carried by a serial port's RTS or DTR line, wired to the DAQ's
// (and the table's) trigger input. fire() asserts the line, stamps the event on the station
// clock, holds it for pulse_ms (a station-clock sleep) and releases it; ids and the train as
// TriggerTimer. The wire reaches the devices, so attached software targets are not called.
//
// connect() opens the port and drives the line to its released level, so a port that cannot
// drive it fails there: Errc::not_supported for a port without modem lines (a pseudo-terminal,
// ENOTTY), Errc::io for any other failure. A failure to drive the line while firing is
// Errc::io (or not_supported) and puts the device in DeviceState::fault.
//
// Lifecycle and threading as Device: unconfigured → connected (port open, line released) →
// active. One thread calls it.

#include <string>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/drivers/serial/config.hpp"
#include "gyrocal/drivers/serial/serial_link.hpp"

namespace gyrocal::drivers::serial {

class ModemTrigger final : public TriggerTimer {
  public:
    ModemTrigger(std::string name, ModemTriggerParams params, Clock& clock);
    ~ModemTrigger() override;

    const ModemTriggerParams& params() const { return params_; }

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<TriggerEvent> do_fire(std::uint32_t id) override;
    Clock& clock() override { return clock_; }

  private:
    // The electrical level for a logical pulse state.
    Result<void> drive(bool pulse);

    ModemTriggerParams params_;
    Clock& clock_;
    SerialLink link_;
};

}  // namespace gyrocal::drivers::serial
