#pragma once
// 7.6 rate consistency Cv and 7.7 pointing consistency Cg. Both compare the gyro readings of
// one 7.4 sequence taken under different conditions (rates, or axis pointings) with those of
// the reference condition (60 °/s, or "up"), point by point.

#include <span>
#include <string>
#include <vector>

#include "gyrocal/api/units.hpp"

namespace gyrocal::metrology {

// Which formula of SPEC's Decision for 7.6 / 7.7.
enum class ConsistencyVariant {
    // default: max over conditions c and points i of |M_c,i − M_ref,i| / |M_ref,i| × 100 %
    from_reference,
    // alternative: max over i of (max_c M_c,i − min_c M_c,i) / |M_ref,i| × 100 %,
    // the conditions c including the reference
    range,
};

struct ConsistencyReading {
    Angle nominal;  // the calibration point, used to match readings across conditions
    Angle gyro;     // M_c,i
};

// The readings of one condition ("60 deg/s", "north").
struct ConsistencySet {
    std::string condition;
    std::vector<ConsistencyReading> readings;
};

// One compared reading: |M_c,i − M_ref,i| / |M_ref,i| × 100 % at point i under condition c.
struct ConsistencyChange {
    std::string condition;
    Angle nominal;
    double percent = 0.0;
};

struct ConsistencyResult {
    double from_reference_percent = 0.0;
    double range_percent = 0.0;
    // Where the from-reference maximum occurs.
    std::string worst_condition;
    Angle worst_point;
    // Every compared reading, by condition in the order given and by the reference's points:
    // what the maximum is taken over, so a plot of the changes draws the analysis's own figures
    // (issue 23.1) and never forms them again from the readings.
    std::vector<ConsistencyChange> changes;

    double value(ConsistencyVariant variant) const {
        return variant == ConsistencyVariant::range ? range_percent : from_reference_percent;
    }
};

// Points are matched by nominal angle (within 1e-9°). Preconditions (std::invalid_argument):
// a non-empty reference; every reading of another set has a reference reading at its point;
// no reference reading at a compared point is zero. Sets may omit reference points.
ConsistencyResult consistency(const ConsistencySet& reference,
                              std::span<const ConsistencySet> others);

// The standard uncertainty of a Cv or Cg at its worst point (issue 11.6), in %: the difference
// M_c,i − M_ref,i of two single readings has u = √(2·R² + u_E² + u_z²), R the single reading's
// repeatability (7.5), u_E the tilt-coupled Earth rate over the difference of the two
// readings' delays, Ωe·cos φ·sin ψ·|t_c − t_ref|/√3 (0 without a latitude), and u_z the zero
// drift over each reading's own run (consistency_drift_term, issue 23.4); divided by
// |M_ref,i|. Preconditions: R, u_E, u_z ≥ 0 and finite, M_ref ≠ 0 (std::invalid_argument).
double consistency_uncertainty_percent(Angle repeatability, Angle earth_term, Angle reference,
                                       Angle drift_term = Angle{});

// The zero drift in the difference of two single readings (issue 23.4): each run is zeroed at
// its start and read t seconds later, so each reading holds a drift within ±D·t, uniform, as
// Appendix A's u(θz); the two runs' drifts are independent: u_z = √((D·t_c)² + (D·t_ref)²)/√3.
// At 1 °/s a 360° run is read some 6 min after its zero, against 8 s at 60 °/s.
// Preconditions: D ≥ 0, t_c, t_ref ≥ 0, all finite (std::invalid_argument).
Angle consistency_drift_term(AngularRate drift_bound, double t_c_s, double t_ref_s);

}  // namespace gyrocal::metrology
