#pragma once
// In-process simulated devices: the station's embedded default (config/sim.yaml). They drive
// the simulator's physics directly (no protocol in between), on the station's Clock, so a
// whole campaign runs in virtual time. All devices of one station share one SimStation.
// They implement the device interfaces of drivers/api like any driver, but belong to the
// simulator (sim/devices, above the physics), since nothing in drivers/ may know sim/; the
// `sim` plugin (gyrocal-sim.so, sim/devices/src/plugin.cpp) makes them from a station file.
//
// Faults in station time (sim.faults.link_loss): while the station says a device's link is
// lost, every operation of that device, connect() and activate() included, fails with
// Errc::io and marks it faulted; after the window, connect() (or disconnect(), connect())
// and activate() bring it back. Run-scoped physics (sim.run_scoped): the turntable's
// begin_run() restarts the station's table and gyro; the DAQ's drops the samples it holds.

#include <deque>
#include <memory>
#include <optional>

#include "gyrocal/api/environment_sensor.hpp"
#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/protocol/counter_unwrapper.hpp"
#include "gyrocal/api/protocol/sample_sequencer.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim::devices {

// The device interfaces' types by their short names. Here they hide the physics' own
// GyroSample and EnvironmentReading, which this file spells gyrocal::sim::.
using drivers::AxisPointer;
using drivers::DeviceStats;
using drivers::EnvironmentReading;
using drivers::EnvironmentSensor;
using drivers::GyroDaq;
using drivers::GyroSample;
using drivers::LatchMode;
using drivers::PositionLatch;
using drivers::TablePosition;
using drivers::TableStatus;
using drivers::TriggerEvent;
using drivers::TriggerTimer;
using drivers::Turntable;

class SimTurntable final : public Turntable, public AxisPointer, public PositionLatch {
  public:
    // latch: hardware with the simulator's coupled trigger line, command without it, unless
    // the station file's driver section says (`latch:`).
    SimTurntable(std::string name, std::shared_ptr<SimStation> station,
                 std::optional<LatchMode> latch = std::nullopt);
    AxisPointer* axis_pointer() override { return this; }
    PositionLatch* position_latch() override { return this; }
    Result<void> set_pointing(Pointing pointing) override;
    Result<void> request_latch(std::uint32_t trigger) override;
    Result<TablePosition> latched_position(std::uint32_t trigger) override;

  protected:
    Result<void> do_connect() override;
    Result<void> do_activate() override;
    void do_disconnect() override {}
    Result<void> do_begin_run(std::string_view run_key) override;
    Result<void> do_end_run(std::string_view run_key) override;
    Result<void> do_zero() override;
    Result<void> do_move_to(Angle target, AngularRate rate) override;
    Result<void> do_move_by(Angle delta, AngularRate rate) override;
    Result<void> do_spin(AngularRate rate) override;
    Result<void> do_stop() override;
    Result<void> do_emergency_stop() override;
    Result<void> do_clear_fault() override;
    Result<TablePosition> do_position() override;
    Result<TableStatus> do_status() override;
    Result<Pointing> do_pointing() override;

  private:
    template <class F>
    Result<void> counted(F&& f);
    Result<void> link();  // fails (and faults the device) while the link is lost
    std::shared_ptr<SimStation> station_;
};

class SimGyroDaq final : public GyroDaq {
  public:
    SimGyroDaq(std::string name, std::shared_ptr<SimStation> station, Seconds poll_interval);

  protected:
    Result<void> do_connect() override;
    Result<void> do_activate() override;
    void do_disconnect() override {}
    Result<void> do_begin_run(std::string_view run_key) override;
    Result<void> do_end_run(std::string_view run_key) override;
    Result<void> do_zero() override;
    Result<GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) override;
    Result<void> do_start_stream(double rate_hz) override;
    Result<void> do_stop_stream() override;
    Result<std::vector<GyroSample>> do_take_samples() override;
    Result<void> do_software_trigger(std::uint32_t trigger) override;

  private:
    Result<void> link();
    void ingest();  // drains the station's port into the queues below
    // The sample as the drivers give it, or nothing for a repeat or a late one (the one rule
    // of protocol/sample_sequencer.hpp, as the CAN and serial drivers apply it).
    std::optional<GyroSample> convert(const gyrocal::sim::GyroSample& s);

    std::shared_ptr<SimStation> station_;
    Seconds poll_interval_;
    int port_ = -1;
    protocol::CounterUnwrapper unwrapper_;
    std::int64_t baseline_ = 0;
    // The station numbers a port's samples from 0 with 64 bits; the low 32 are the wire's.
    protocol::SampleSequencer sequencer_{32};
    std::uint32_t lost_carry_ = 0;  // lost before the zero's baseline, passed on to the next
    protocol::SampleQueue<GyroSample> streamed_;
    std::deque<GyroSample> latched_;
};

class SimTrigger final : public TriggerTimer {
  public:
    SimTrigger(std::string name, std::shared_ptr<SimStation> station);

  protected:
    Result<void> do_connect() override { return link(); }
    Result<void> do_activate() override { return link(); }
    void do_disconnect() override {}
    Result<TriggerEvent> do_fire(std::uint32_t id) override;
    Clock& clock() override { return station_->clock(); }

  private:
    Result<void> link();
    std::shared_ptr<SimStation> station_;
};

class SimEnvironment final : public EnvironmentSensor {
  public:
    SimEnvironment(std::string name, std::shared_ptr<SimStation> station);

  protected:
    Result<void> do_connect() override { return link(); }
    Result<void> do_activate() override { return link(); }
    void do_disconnect() override {}
    Result<EnvironmentReading> do_read() override;

  private:
    Result<void> link();
    std::shared_ptr<SimStation> station_;
};

}  // namespace gyrocal::sim::devices
