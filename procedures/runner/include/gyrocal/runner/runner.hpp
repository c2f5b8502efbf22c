#pragma once
// Executes a compiled procedure (engine::Plan) against a station's devices and collects its
// readings in the `gyrocal analyze` format. The runner owns the clause 7 mechanics a plan
// leaves to it: waiting for the table to be in position, checking the spec's rotation-time
// bounds, zeroing both readings at one instant, one trigger per reading (averaged over the
// sample's window), the Appendix A read-delay bound, pointing changes (motorised or
// prompted), and the laboratory conditions.
//
// Thread: one (the caller's); every wait goes through the station Clock, so on a VirtualClock
// a whole campaign runs in seconds. A reading is handed to on_reading before the runner moves
// on (the daemon commits it to its journal there; an error there stops the runner).
//
// Runs are the checkpoint unit (engine/plan.hpp). The runner tells every device and its
// caller when a run starts and ends, and can start at any run (resume). Every wait is sliced
// and asks on_interrupt_check between slices, so a pause, an abort, a suspender or a shutdown
// stops the table within one slice; run() then returns Errc::interrupted and the interrupted
// run is to be redone.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/engine/plan.hpp"

namespace gyrocal::runner {

// Waiting for the table: a move's (or a re-pointing's) arrival is predicted from the station's
// motion profile (engine::move_time_s). Until then the runner only watches for a fault, one
// status read every `motion_watch`, its last sleep ending exactly at the predicted arrival;
// from there it polls every `status_poll` until the table reports in position. So the
// station time lost to polling is under one `status_poll` a move, and a long slow move costs
// a status read a `motion_watch`, not one every few milliseconds.
struct RunnerOptions {
    Seconds status_poll{0.002};         // between status polls once the table is due in position
    Seconds motion_watch{0.5};          // between fault checks while it is still on its way
    Seconds latch_timeout{2.0};         // for a latched gyro sample
    int latch_retries = 2;              // new triggers after a lost latched sample
    double samples_per_second = 10.0;   // triggers per second of a sample's averaging window
    Seconds move_timeout_margin{30.0};  // beyond the predicted move time before giving up
    Seconds interrupt_slice{1.0};       // longest wait between two interrupt checks
};

// Where run() starts. A resumed session starts at its first unfinished run r: the runner
// points the axis as it was at the end of run r − 1, moves a virtual clock on to
// `station_time` (the end of run r − 1 as journalled, so a simulated laboratory is where it
// was), then executes the ops between runs r − 1 and r and everything after.
struct StartAt {
    std::size_t run = 0;
    std::optional<Clock::time_point> station_time;
};

// A reading as the runner hands it over, with where and when it was taken.
struct ReadingRecord {
    const analysis::RawReading& reading;
    std::size_t run = 0;           // index into Plan::runs
    std::size_t index = 0;         // the reading's position in the plan (engine::Sample::reading)
    std::uint32_t trigger_id = 0;  // the first trigger of its averaging window
    double station_time_s = 0.0;   // after its window, on the station clock
    std::optional<double> temperature_c;  // the laboratory right after the reading
    std::optional<double> humidity_pct;
};

// A chunk of a static record (engine::StaticRecord, issue 27 item 1) as the runner hands it
// over: up to kStaticChunkSamples consecutive stream samples at a constant interval.
//
// Segments: a record's samples are gap-free within a segment. A resumed record (the daemon
// restarted, the session was paused, or its run was redone) and a record whose stream lost
// samples start a new segment, numbered on from the journal's: the time between two
// segments is unknown (the DAQ may have restarted, nothing was counted), so no constant
// interval spans it, and joining them would put a step into the angle that the Allan
// deviation reads as rate random walk. A resumed record records what is left of its duration;
// static.csv and the analysis take the longest segment.
struct StaticChunk {
    std::size_t run = 0;
    std::size_t record = 0;         // engine::StaticRecord::record
    std::int64_t segment = 0;       // 0, 1, … per record
    std::int64_t chunk = 0;         // 0, 1, … within the segment
    std::int64_t first_sample = 0;  // the segment's index of counts[0]
    double rate_hz = 0.0;
    double t0_s = 0.0;  // station time of counts[0] (the samples are 1/rate_hz apart)
    std::vector<std::int64_t> counts;  // cumulative gyro counts since the run's zero
};
// What the journal holds of a record already: the segment to number the next one and the
// seconds of samples committed (over every segment).
struct StaticResume {
    std::int64_t next_segment = 0;
    double recorded_s = 0.0;
};

struct Progress {
    std::size_t op = 0;
    std::size_t ops = 0;
    std::size_t run = engine::kNoRun;
    std::size_t runs = 0;
    std::size_t readings = 0;        // taken by this run() call
    std::size_t readings_total = 0;  // in the plan
    double elapsed_s = 0.0;          // station time since the start
    double eta_s = 0.0;              // station time still to go, from the dry-run estimate
    double percent = 0.0;
    std::string step;  // describe(op)
};

// The laboratory's conditions over the readings: noted right after each one.
struct Conditions {
    std::optional<double> temperature_min_c, temperature_max_c;
    std::optional<double> humidity_min_pct, humidity_max_pct;
    void add(double temperature_c, double humidity_pct);
};

// A warm-up (clause 7: the gyro completes its warm-up before any calibration; 7.3's hour) is
// a dwell of a run before the run's first zero: the instrument at rest, nothing measured yet.
bool is_warm_up(const engine::Plan& plan, std::size_t op_index);

class Runner {
  public:
    using ProgressFn = std::function<void(const Progress&)>;
    // Answers an operator prompt (a pointing change the table cannot make itself, a `prompt:`
    // step): true to go on, false to abort the session.
    using PromptFn = std::function<bool(const std::string& text)>;
    using ReadingFn = std::function<Result<void>(const ReadingRecord&)>;
    // A run's start (before its first op) and end (after its last reading): an error stops
    // the runner. The end comes with the flags raised during the run.
    using RunStartFn = std::function<Result<void>(const engine::Run&)>;
    using RunEndFn =
        std::function<Result<void>(const engine::Run&, std::span<const analysis::Flag>)>;
    // A flag raised between runs (an environment check, a pointing change).
    using FlagFn = std::function<void(const analysis::Flag&)>;
    // Asked between wait slices and ops: true stops the table and returns Errc::interrupted.
    using InterruptFn = std::function<bool()>;
    // Asked before a warm-up dwell (is_warm_up): true to wait it, false to skip it (a redone
    // run whose instrument stayed powered and warm, issue 24.1). Without it every warm-up is
    // waited.
    using WarmUpFn = std::function<bool(const engine::Op& op, double duration_s)>;
    // A static record's chunk, committed (to the journal's chain) before the runner takes the
    // next; an error stops the runner. And where a record stands before it starts (none: from
    // segment 0, the whole duration).
    using StaticChunkFn = std::function<Result<void>(const StaticChunk&)>;
    using StaticResumeFn = std::function<StaticResume(std::size_t run, std::size_t record)>;

    Runner(const engine::Plan& plan, const engine::StationLimits& limits,
           drivers::StationDevices& devices, Clock& clock, RunnerOptions options = {});

    void on_progress(ProgressFn f) { progress_ = std::move(f); }
    void on_prompt(PromptFn f) { prompt_ = std::move(f); }
    void on_reading(ReadingFn f) { reading_ = std::move(f); }
    void on_run_start(RunStartFn f) { run_start_ = std::move(f); }
    void on_run_end(RunEndFn f) { run_end_ = std::move(f); }
    void on_flag(FlagFn f) { flag_ = std::move(f); }
    void on_interrupt_check(InterruptFn f) { interrupt_ = std::move(f); }
    void on_warm_up(WarmUpFn f) { warm_up_ = std::move(f); }
    void on_static_chunk(StaticChunkFn f) { static_chunk_ = std::move(f); }
    void on_static_resume(StaticResumeFn f) { static_resume_ = std::move(f); }

    // Connects and activates the devices, then runs the ops from `from`. An error (or an
    // interrupt) stops the table and returns; the readings taken so far stay available.
    Result<void> run(StartAt from = {});

    const std::vector<analysis::RawReading>& readings() const { return readings_; }
    const std::vector<analysis::Flag>& flags() const { return flags_; }
    // When the first op began, after the devices opened and activated (their init sequences):
    // the procedure's own time runs from here.
    Clock::time_point ops_started() const { return start_; }
    const Conditions& conditions() const { return conditions_; }

  private:
    Result<void> execute(const engine::Op& op);
    Result<void> move(double target_deg, double rate_deg_s, std::optional<double> max_time_s,
                      bool relative, const engine::Op& op);
    // The stream rate that follows a narrow gyro counter through a move, 0 when none is needed.
    Result<double> counter_follow_rate(double distance_deg, double rate_deg_s,
                                       const engine::Op& op) const;
    // Stops that stream and refuses the move if the counter could have wrapped unseen.
    Result<void> check_counter_followed(double distance_deg, double rate_deg_s, double rate_hz,
                                        const engine::Op& op);
    // Waits until the table is in position: watching until `arrival` (the predicted end of
    // the motion), then polling, up to `timeout` after `arrival`.
    // Until the table stands still (a resumed runner: the last one's stop may be braking it).
    Result<void> wait_at_rest();
    Result<void> wait_in_position(Clock::time_point arrival, Seconds timeout, const engine::Op& op);
    // Until the in-position flag has held for limits_.in_position_hold_ms in every status
    // read, reads at most a quarter of the hold apart (in_position.cpp; issue 24.4).
    Result<void> hold_in_position(const engine::Op& op);
    // A settle step: its last in_position_hold_ms spent on hold_in_position after a move.
    Result<void> settle(double duration_s, std::optional<Clock::time_point> at_rest,
                        const engine::Op& op);
    // One status read of the hold's chain: true when in position (a fault is an error).
    Result<bool> hold_read(const engine::Op& op);
    // The turntable's and the gyro's link reopenings so far (DeviceStats::reconnects).
    std::uint64_t link_reopenings() const;
    // Flags a reading whose window ran long for the link, and one during which a link was
    // reopened (a hang-up the driver resolved: its device log says how).
    void flag_window(const engine::Sample& s, const engine::Op& op, double window_s,
                     double max_latch_s, int retried, std::uint64_t reopened);
    Result<void> zero(const engine::Zero& z);
    Result<void> sample(const engine::Sample& s, const engine::Op& op);
    Result<void> set_pointing(const engine::SetPointing& p, const engine::Op& op);
    Result<void> check_environment(const engine::CheckEnvironment& c, const engine::Op& op);
    Result<void> compensate_earth_rate(const engine::EarthRateCompensation& c,
                                       const engine::Op& op);
    // runner_static.cpp: the stream at rest, chunk by chunk (issue 27 item 1).
    Result<void> static_record(const engine::StaticRecord& r, const engine::Op& op);
    // What one reading's triggers noticed, for its flags.
    struct ReadingNotes {
        int retried = 0;  // latched samples lost and retried
        std::string retry_reason;
        std::uint64_t frames_lost = 0;
        bool lost_unknown =
            false;  // a sample came after a reopened link (GyroSample::lost_unknown)
        bool warmup = false;
        int unlatched = 0;  // triggers at which the table was read, not latched
        double max_skew_s = 0.0;
        std::string unlatched_reason;
        bool not_in_position = false;
        int out_of_position = 0;  // latches whose status showed the table out of position
    };
    struct Latched {
        drivers::GyroSample gyro;
        double table_deg = 0.0;
        std::uint32_t trigger = 0;
        std::optional<bool> in_position;  // the table's bit 2 read with its latch, if it was
        bool deferred = false;            // table_deg is still to be read from the latch FIFO
    };
    // One trigger of a reading: the gyro's latched sample and the table's position, retrying
    // a lost sample; a fault bit in either is Errc::fault. defer_table: the table's position
    // is left to take_from_fifo (Latched::deferred).
    Result<Latched> latch_one(const engine::Op& op, ReadingNotes& notes, bool defer_table = false);
    // Reads the deferred slots' positions from the latch FIFO in one request; a trigger the FIFO
    // does not hold is read now and flagged table_unlatched, a latch out of position is taken
    // again by a single latch after the hold (in_position.cpp).
    Result<void> take_from_fifo(drivers::LatchFifo& fifo, std::vector<Latched>& slots,
                                const engine::Op& op, ReadingNotes& notes);
    // Raises the reading's flags; returns their codes (raw.csv's `flags` cell).
    std::vector<std::string> flag_reading(const engine::Sample& s, const engine::Op& op,
                                          const ReadingNotes& notes);
    // Waits d on the station clock in slices, checking for an interrupt between them.
    Result<void> wait_for(Clock::duration d);
    // The same, until t; at once when t has passed.
    Result<void> wait_until(Clock::time_point t);
    Result<void> check_interrupt() const;
    Result<void> begin_run(const engine::Run& run);
    Result<void> end_run(const engine::Run& run);
    void flag(std::string code, std::string message);
    // Reads the laboratory's conditions into conditions_; nullopt without a sensor.
    std::optional<std::pair<double, double>> note_environment();
    double now_s() const;
    // Progress at op i, `into_s` of station time into it (done: the op has ended). Reported
    // before each op and every wait slice of a dwell or settle too, so the step, the percent
    // and the ETA advance on the station clock through an hour's warm-up (issue 24.3).
    void report_progress(std::size_t i, double into_s, bool done);

    const engine::Plan& plan_;
    engine::StationLimits limits_;
    drivers::StationDevices& devices_;
    Clock& clock_;
    RunnerOptions options_;
    ProgressFn progress_;
    PromptFn prompt_;
    ReadingFn reading_;
    RunStartFn run_start_;
    RunEndFn run_end_;
    FlagFn flag_;
    InterruptFn interrupt_;
    WarmUpFn warm_up_;
    StaticChunkFn static_chunk_;
    StaticResumeFn static_resume_;
    // For report_progress: the plan's estimated total, the ops' estimate before the current
    // one, the readings taken, and the op a wait slice belongs to (none outside a dwell).
    double total_s_ = 0.0;
    double done_s_ = 0.0;
    std::size_t taken_ = 0;
    std::optional<std::size_t> waiting_op_;
    Clock::time_point waiting_since_;
    std::size_t current_run_ = engine::kNoRun;
    std::size_t run_flags_begin_ = 0;  // flags_ index where the current run's flags start

    Clock::time_point start_;
    Clock::time_point run_zero_;  // the last zero of both readings: t_s counts from it
    // While a move is followed (a narrow counter streamed through it): the stream samples
    // taken so far. wait_for drains the DAQ into it every kFollowDrain, as a host must: a CAN
    // receive queue left unread overflows in about a second at 100 Hz and the bus drops the
    // frames, so the wraps they carried would be lost (issue 16.2, found by the
    // independent peer).
    bool following_ = false;
    std::vector<drivers::GyroSample> followed_;
    // The in-position hold (issue 24.4): held_ once the flag has held since the last move or
    // re-pointing (true before any: nothing to bounce); held_since_ the first read of an
    // unbroken chain of in-position reads, the last of which returned at last_hold_read_.
    bool held_ = true;
    // When the last move's in-position read saw the table at rest (for the settle after it).
    std::optional<Clock::time_point> seen_at_rest_;
    // The table's position as the runner left it (a move's target once in position, 0 after
    // a zero); nullopt when unknown (a new runner, a prompt, a re-pointing, a failed move).
    std::optional<double> known_position_deg_;
    // The op after the one under way zeroes the table (a settle ends half a round trip early
    // then: in_position.cpp).
    bool next_is_table_zero_ = false;
    // A move_to closer than this to where the table is sends nothing.
    static constexpr double kSameAngleDeg = 1e-9;
    std::optional<Clock::time_point> held_since_;
    Clock::time_point last_hold_read_{};
    std::vector<double> durations_;
    std::vector<analysis::RawReading> readings_;
    std::vector<analysis::Flag> flags_;
    Conditions conditions_;
    std::optional<Pointing> compensated_for_;  // the pointing of the last Earth-rate compensation
};

}  // namespace gyrocal::runner
