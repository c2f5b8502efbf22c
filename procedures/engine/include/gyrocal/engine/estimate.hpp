#pragma once
// The dry run: station time of a plan, with the station's own motion profile, and a
// printable summary. Moves nothing.

#include <iosfwd>
#include <vector>

#include "gyrocal/engine/plan.hpp"

namespace gyrocal::engine {

// Time of a trapezoidal move over `distance_deg` with peak rate `rate_deg_s` and
// acceleration `accel_deg_s2` (triangular when the rate cannot be reached):
//   d ≥ v²/a: t = d/v + v/a;  otherwise t = 2·√(d/a).
double move_time_s(double distance_deg, double rate_deg_s, double accel_deg_s2);

// The dry run one op at a time, so the compiler can keep the plan's station time as it adds
// ops (the kMaxStationTimeS budget) with the same figures as op_durations_s.
class DryRun {
  public:
    explicit DryRun(const StationLimits& limits)
        : limits_(&limits), pointing_(limits.initial_pointing) {}
    // Station seconds of `op` from the state the previous ops left.
    double advance(const Op& op);

  private:
    const StationLimits* limits_;
    double position_deg_ = 0.0;
    Pointing pointing_;
};

// Station seconds of each op, in plan order: moves by the trapezoid from the position the
// previous ops left (0° at start; a turntable zero resets it), settles and dwells by their
// length, samples by their averaging time, a static record by its duration, a pointing change by limits.pointing_time_s
// (0 when the axis already points there), prompts and checks 0.
std::vector<double> op_durations_s(const Plan& plan, const StationLimits& limits);
double estimate_duration(const Plan& plan, const StationLimits& limits);

// The plan for people: header, one line per run (key, readings, station time) and per op
// between runs, and the total.
void write_plan_summary(std::ostream& out, const Plan& plan, const StationLimits& limits);

}  // namespace gyrocal::engine
