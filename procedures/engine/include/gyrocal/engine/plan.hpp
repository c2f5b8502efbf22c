#pragma once
// A compiled procedure: a flat list of primitive operations (as a Bluesky plan is a stream of
// messages), grouped into runs. The runner executes `ops` in order against the device
// interfaces; nothing here does I/O.
//
// Runs are the checkpoint unit (DESIGN "Sessions, persistence, resume"): every reading
// belongs to exactly one run, and a resumed session restarts the first run whose readings
// are not all committed. To resume at run r the runner:
//   1. finds r by its `key` (stable across compilations of the same procedure files), not by
//      its index, so an edited procedure cannot silently pair old readings with new runs;
//   2. brings the axis to `runs[r].pointing` (a SetPointing op, motorised or prompted);
//   3. executes ops from `runs[r].first_op`. Each run begins by returning the table to 0° and
//      zeroing both readings, so a restarted run is valid whatever state the crash left.
// Ops with run == kNoRun (pointing changes, prompts, environment checks, the final return
// to 0°) lie between runs; they may be replayed or skipped on resume, and take no readings.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/pointing.hpp"
#include "gyrocal/results/catalogue.hpp"

namespace gyrocal::engine {

// What a sample reads (docs/metrology.md "Raw data CSV"): K (7.1 counts), Bs (7.3 gyro at rest),
// E (7.4–7.7 gyro and table at a calibration point). The catalogue's one reading type.
using Item = results::ReadingKind;

// The Appendix B items an `analysis:` block may ask for: the catalogue's ids (issue 23.1).
using AnalysisItem = results::ItemId;
using results::to_string;

// The station's capabilities the validator and the dry run need. Read from the station file
// (read_station_limits, through the station model of procedures/station).
struct StationLimits {
    double max_rate_deg_s = 300.0;  // clause 6.1: 0–300 °/s
    double accel_deg_s2 = 120.0;
    bool motorised_pointing = false;  // false: set_pointing becomes an operator prompt
    double pointing_time_s = 20.0;    // time to change the axis pointing (either way)
    // turntable.in_position_hold_ms: how long the in-position flag must hold, in every status
    // read, before a reading (docs/protocols.md "In position"; issue 24.4).
    int in_position_hold_ms = 200;
    double max_angle_deg = 360.0;  // |move_to target| and |move_by step|: clause 6.1 range
    Pointing initial_pointing = Pointing::up;
    // How the instrument's own Earth-rate compensation (clause 7, "完成预热和地速补偿") is set
    // (station key gyro.earth_rate_compensation): by the operator at each
    // earth_rate_compensation step (a prompt), by the instrument itself as it tracks its
    // pointing (recorded, no prompt), or not at all (recorded and flagged).
    enum class Compensation { operator_set, automatic, none };
    Compensation earth_rate_compensation = Compensation::operator_set;
    std::optional<double> latitude_deg;  // site.latitude_deg, for the rate the step states
    // procedure.max_read_delay_s: the Appendix A bound the analysis times late readings by.
    std::optional<double> max_read_delay_s;
    // gyro.counts_per_deg: the instrument's nominal scale factor. With it the runner follows a
    // counter that could wrap during a move (a 16-bit counter wraps every 23.7° at 2768
    // counts/°) by streaming through the move; without it such a counter is refused.
    std::optional<double> gyro_counts_per_deg;
};

// The labels a reading carries into raw.csv (the `gyrocal analyze` columns the plan knows;
// t_s, table_deg, gyro_counts and gyro_deg are measured). Cells that do not apply to the
// item are empty: K has point, rate and pointing; Bs has pointing; E has all five.
struct ReadingLabels {
    Item item = Item::E;
    std::optional<int> repeat;  // 1-based
    std::optional<double> rate_deg_s;
    Pointing pointing = Pointing::up;
    std::optional<double> point_deg;
};

// Absolute move (after the last zero) at a rate. max_time_s: the spec's bound on the rotation
// time (motion from start to stop), checked by the runner.
struct MoveTo {
    double angle_deg = 0.0;
    double rate_deg_s = 0.0;
    std::optional<double> max_time_s;
};
struct MoveBy {
    double delta_deg = 0.0;
    double rate_deg_s = 0.0;
    std::optional<double> max_time_s;
};
// Zero (or baseline) the turntable and/or the gyro at the same instant.
struct Zero {
    bool turntable = false;
    bool gyro = false;
};
// Wait for the table to be in position and quiet (settle) or at rest by the spec (dwell).
struct Settle {
    double duration_s = 0.0;
};
struct Dwell {
    double duration_s = 0.0;
};
// One reading: one trigger, gyro (and table) averaged over average_s. max_delay_s: Appendix A
// bound on the time from the run's zero to the reading; the runner flags a reading beyond it.
struct Sample {
    ReadingLabels labels;
    double average_s = 0.0;
    std::optional<double> max_delay_s;
    std::size_t reading = 0;  // index of the reading in the plan, 0-based
};
// Point the axis; when the table cannot (motorised == false) the runner prompts the operator.
struct SetPointing {
    Pointing pointing = Pointing::up;
    bool motorised = false;
};
// Ask the operator to confirm `text` before going on.
struct Prompt {
    std::string text;
};
// Clause 7: the instrument's Earth-rate compensation for the pointing in effect, set (or
// confirmed) and recorded before 7.3 and after each re-pointing. The runner skips it when the
// last compensation was for the same pointing.
struct EarthRateCompensation {
    Pointing pointing = Pointing::up;
    bool operator_set = true;  // the station's gyro.earth_rate_compensation is `operator`
};
// Clause 6.2 conditions: the runner checks them now and keeps watching them (suspender)
// until the next check_environment.
struct Band {
    double low = 0.0;
    double high = 0.0;
};
struct CheckEnvironment {
    std::optional<Band> temperature_c;
    std::optional<double> max_temperature_drift_c_h;
    std::optional<Band> humidity_pct;
};

// Issue 27 item 1: the gyro's counts streamed at `rate_hz` for `duration_s` at rest, for the
// Allan-deviation analysis (IEEE Std 952 Annex C; a supplementary item, outside the
// specification). Inside a run, after its zero; the runner hands it over in chunks of
// kStaticChunkSamples, each committed to the journal's chain before the next is taken, so a
// crash loses at most one chunk. A resumed record is a new segment (runner.hpp).
struct StaticRecord {
    double duration_s = 0.0;
    double rate_hz = 0.0;
    std::size_t record = 0;  // index of the record in the plan, 0-based
};
inline constexpr std::size_t kStaticChunkSamples = 1000;

using OpKind = std::variant<MoveTo, MoveBy, Zero, Settle, Dwell, Sample, SetPointing, Prompt,
                            CheckEnvironment, EarthRateCompensation, StaticRecord>;

inline constexpr std::size_t kNoRun = std::numeric_limits<std::size_t>::max();

struct Op {
    OpKind kind;
    SourceLocation where;      // the step in its procedure file
    std::size_t run = kNoRun;  // index into Plan::runs
};

struct Run {
    std::size_t index = 0;
    // "7.4/rate=60/pointing=up/repeat=3/stop=90": spec clause of the file that holds the run,
    // the labels of its readings, then the loop variables in scope (outer first).
    std::string key;
    std::string spec_clause;
    SourceLocation where;
    std::size_t first_op = 0;  // [first_op, end_op) in Plan::ops
    std::size_t end_op = 0;
    Pointing pointing = Pointing::up;  // in effect during the run
    std::size_t readings = 0;
};

// An iteration of a `reuse: true` loop that was not compiled because runs with the same keys
// come earlier in the plan (SPEC 7.6: "the 60 °/s set need not be repeated").
struct Reuse {
    std::string key;
    SourceLocation where;
};

struct Plan {
    std::string procedure;  // the top file's `procedure:` name
    std::string spec_clause;
    std::string title;
    std::string source;              // top file
    std::vector<std::string> files;  // every file compiled, top first
    std::vector<Op> ops;
    std::vector<Run> runs;
    std::vector<Reuse> reused;
    std::vector<AnalysisItem> analysis;
    std::string consistency = "from-reference";  // SPEC 7.6 Decision: or "range"
    std::size_t readings = 0;
    std::size_t static_records = 0;  // StaticRecord ops
};

// One line describing an op: "move_to 90 deg at 60 deg/s (max 3.5 s)".
std::string describe(const Op& op);

}  // namespace gyrocal::engine
