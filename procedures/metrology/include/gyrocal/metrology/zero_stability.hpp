#pragma once
// 7.3 zero stability (zero drift) Bs.

#include <cstddef>
#include <optional>
#include <span>

#include "gyrocal/api/units.hpp"
#include "gyrocal/metrology/item_uncertainty.hpp"

namespace gyrocal::metrology {

// One reading Mᵤ of the gyro at rest, taken `t_s` seconds after some fixed origin.
struct ZeroReading {
    double t_s = 0.0;
    Angle reading;
};

struct ZeroStabilityResult {
    AngularRate bs;           // 7.3: Bs = s(M) / T, s the Bessel standard deviation (Decision)
    AngularRate range_based;  // 3.3: (max M − min M) / T, reported beside it
    double span_h = 0.0;      // T: time from the first to the last reading, hours
    std::size_t readings = 0;
    std::optional<ItemUncertainty> u_bs;  // of Bs, in °/h (issue 23.4)
};

// Preconditions: at least two readings, and T > 0; otherwise std::invalid_argument.
// The readings may come in any order; T is taken from the earliest to the latest.
ZeroStabilityResult zero_stability(std::span<const ZeroReading> readings);

}  // namespace gyrocal::metrology
