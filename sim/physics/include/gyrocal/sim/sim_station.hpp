#pragma once
// The simulated station: turntable, gyro and laboratory evaluated at clock.now(). The one
// object every protocol server and in-process driver shares.
//
// Thread safety: every public method locks; servers call it from their own threads. Time:
// the station never advances the clock; it integrates its physics up to clock.now() on each
// call (DESIGN "Time": only the runner thread advances virtual time).
//
// Station time (every `t` the station reports, and the time of the environment and of the
// scheduled faults) is seconds since the clock's time at construction. The table and the
// gyro run on their own model time, which is station time unless `run_scoped` is on: then
// begin_run() powers both up afresh, so a reading depends only on the run being measured and
// a session resumed after a crash repeats the readings of an uninterrupted one.

#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/pointing.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/sim/environment_model.hpp"
#include "gyrocal/sim/gyro_model.hpp"
#include "gyrocal/sim/params.hpp"
#include "gyrocal/sim/turntable_model.hpp"

namespace gyrocal::sim {

struct SimParams {
    std::uint64_t seed = 1;
    // begin_run() restarts the table and the gyro with noise seeded by the run key
    // (sim.run_scoped); off, the physics runs continuously from power-on.
    bool run_scoped = false;
    // One trigger line wired to both the DAQ and the controller's latch input (true, the
    // default), so a trigger at either latches both; false: separate controllers, the table
    // latching only when told (Modbus command 9, TRG) and the gyro only on its own trigger
    // (a software trigger, SYNC, the trigger line), as issue 10's decoupled simulator.
    bool coupled_trigger = true;
    TurntableParams turntable;
    GyroParams gyro;
    SiteParams site;
    EnvironmentParams environment;
};

struct TableSnapshot {
    double t = 0.0;
    double position_deg = 0.0;  // reported, relative to the zero
    double rate_deg_s = 0.0;
    double target_deg = 0.0;
    TurntableStatus status;
    Pointing pointing = Pointing::up;
};

struct TableLatch {
    std::uint32_t trigger_id = 0;
    double t = 0.0;
    double position_deg = 0.0;
    std::uint16_t status_bits = 0;  // the status word at the latch (the FIFO's entries carry it)
};

struct GyroSample {
    std::uint64_t sequence = 0;    // per DAQ port, from 0
    std::uint32_t trigger_id = 0;  // 0 for streamed samples
    bool latched = false;          // answers a trigger
    GyroReading reading;
    std::uint8_t status = 0;  // the instrument's own bits (warm-up 0x04, fault 0x80) at the time
};

struct EnvironmentReading {
    double t = 0.0;
    double temperature_c = 0.0;
    double humidity_pct = 0.0;
};

// What the station knows that a real one would not: for tests checking recovered values.
struct Truth {
    double t = 0.0;
    double table_true_deg = 0.0;
    double table_position_deg = 0.0;
    double sensed_deg = 0.0;  // since the DAQ's zero
    double k_true = 0.0;
    double bias_deg_h = 0.0;
    std::uint64_t moves = 0;
};

// A scheduled loss of an in-process device's link (sim.faults.link_loss): every operation
// of that device fails during [start_s, start_s + duration_s) of station time.
// sim.faults.gyro_status: the instrument reports `bits` (protocol/gyro_status.hpp: warm-up
// 0x04, fault 0x80) in every sample taken in [start_s, start_s + duration_s) of station time;
// or, with `lose_frame`, every such sample follows one the host never receives (its sequence
// number skips one, as after a frame lost on the link).
struct GyroStatusWindow {
    std::uint8_t bits = 0;
    double start_s = 0.0;
    double duration_s = 0.0;
    bool lose_frame = false;
};

struct LinkLossWindow {
    drivers::DeviceKind device = drivers::DeviceKind::gyro;
    double start_s = 0.0;
    double duration_s = 0.0;
};

class SimStation {
  public:
    SimStation(const SimParams& params, Clock& clock);
    SimStation(const SimStation&) = delete;
    SimStation& operator=(const SimStation&) = delete;

    // The start of a run (engine::Run, called through the sim turntable's begin_run). With
    // run_scoped on, at the current instant: a new table and gyro, seeded from the station's
    // seed and the run key's FNV-1a hash, with their own time origin here, so that noise,
    // bias state, positioning-error draws, the table's unwrapped angle (0) and the gyro's
    // integrated angle (0) all restart. The axis keeps the pointing in effect now (not busy);
    // a motion in progress is abandoned (the new table is at rest); the latch and the DAQ
    // ports' pending samples are dropped. The environment keeps running. Off: does nothing.
    void begin_run(std::string_view run_key);

    // Turntable commands.
    Result<void> move_to(double target_deg, double rate_deg_s);
    Result<void> move_by(double delta_deg, double rate_deg_s);
    Result<void> spin(double rate_deg_s);
    Result<void> stop();
    void emergency_stop();
    Result<void> clear_fault();
    Result<void> zero_table();
    Result<void> set_pointing(Pointing pointing);
    TableSnapshot table();
    std::optional<TableLatch> table_latch();
    // The last `n` latches, newest first (the controller's latch FIFO, docs/protocols.md "The
    // latch FIFO"); fewer before as many were taken. Reset with the run, as the latch is.
    std::vector<TableLatch> table_latches(std::size_t n);

    // Gyro DAQ. Each protocol server opens its own port: its own stream setting, sample
    // queue and sequence numbers.
    int open_daq_port();
    void daq_zero();
    void daq_stream(int port, double rate_hz);  // 0 stops streaming
    std::vector<GyroSample> daq_drain(int port);
    GyroSample daq_read(int port);  // an instantaneous, unlatched reading
    std::uint64_t daq_overruns(int port);
    // The instrument's own status bits now (warm-up 0x04, fault 0x80; sim.faults.gyro_status),
    // as every sample taken now carries them and the CAN heartbeat reports them.
    std::uint8_t daq_status() const;

    // The DAQ's trigger input (its software trigger, SYNC, the trigger line): latches a gyro
    // sample under `trigger_id` on every port; coupled, the table's position too.
    void trigger(std::uint32_t trigger_id);
    // The controller's latch request (Modbus command 9, TRG): latches the table's position
    // under `trigger_id`; coupled, a gyro sample too, unless the table is latched under this
    // id already (a host trigger reaches the DAQ, then the table: one line, one latch).
    void latch_table(std::uint32_t trigger_id);
    bool coupled_trigger() const { return params_.coupled_trigger; }

    EnvironmentReading environment();

    // Physical fault injection.
    void inject_stall();
    void inject_drive_fault();
    void inject_short_of_position(double arcsec);
    void press_estop();
    void release_estop();
    void set_remote(bool remote);  // the panel's local/remote key (TurntableModel::set_remote)
    void add_temperature_excursion(double delta_c, double ramp_s, double hold_s);
    void add_humidity_excursion(double delta_pct, double ramp_s, double hold_s);
    // Excursions scheduled at e.start_s of station time (sim.faults).
    void add_temperature_excursion(const Excursion& e);
    void add_humidity_excursion(const Excursion& e);
    void add_link_loss(const LinkLossWindow& window);
    void add_gyro_status(const GyroStatusWindow& window);
    bool link_lost(drivers::DeviceKind device, double t_s) const;
    bool link_lost(drivers::DeviceKind device) const;  // at now_s()
    void set_counter_near_wrap(std::uint32_t counts_before_wrap);

    Truth truth();
    const SimParams& params() const { return params_; }
    Clock& clock() { return clock_; }
    double now_s() const;

  private:
    struct DaqPort {
        double rate_hz = 0.0;
        std::uint64_t next_tick = 0;  // index n of the next tick time n / rate_hz
        std::uint64_t sequence = 0;
        std::uint64_t overruns = 0;
        std::deque<GyroSample> queue;
    };
    void advance_locked(double t);
    // Locks, integrates the physics up to now, and runs f(now) under the lock; `now` is model
    // time (see model_now_s).
    template <class F>
    auto at_now(F&& f) {
        const std::lock_guard<std::mutex> lock(mutex_);
        const double now = model_now_s();
        advance_locked(now);
        return f(now);
    }
    void push_locked(DaqPort& port, GyroSample sample);
    // The table latched now under `trigger_id`: latch_ and the front of latches_.
    void record_latch_locked(std::uint32_t trigger_id, double now);
    static constexpr std::size_t kLatchHistory = 64;
    // Model time of the table and the gyro: seconds since origin_, from the clock's integer
    // nanoseconds, so that the same instants of a run give the same doubles wherever the run
    // starts. Station time is the same with epoch_ in place of origin_.
    double model_now_s() const;
    double station_time(double model_t) const;  // model time → station time
    GyroReading reading_locked() const;         // the gyro's reading, t in station time
    std::uint8_t gyro_status_locked(double station_t) const;

    SimParams params_;
    Clock& clock_;
    Clock::time_point epoch_;
    Clock::time_point origin_;  // model time 0: epoch_, or the start of the current run
    std::vector<LinkLossWindow> link_losses_;
    std::vector<GyroStatusWindow> gyro_status_;
    mutable std::mutex mutex_;
    TurntableModel table_;
    GyroModel gyro_;
    EnvironmentModel env_;
    std::optional<TableLatch> latch_;
    std::deque<TableLatch> latches_;  // newest first, at most kLatchHistory
    bool remote_ = true;  // kept across begin_run: the key is the panel's, not the model's
    std::vector<DaqPort> ports_;
    double t_ = 0.0;
};

}  // namespace gyrocal::sim
