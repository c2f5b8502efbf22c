#pragma once
// The plausibility of a measured K against what the station declares (issue 23.6): a counter
// read at the wrong width or counted against the table's sense gives a K that 7.1's formula
// accepts, and a certificate would state it. Private to the analysis.

#include <optional>
#include <span>
#include <string>

#include "gyrocal/analysis/station_inputs.hpp"

namespace gyrocal::analysis::detail {

// One K run as 7.1 divides it: the count Cᵢ and the angle θᵢ in inertial space, degrees.
struct KRunFigures {
    double counts = 0.0;
    double inertial_deg = 0.0;
};

// Why `k` (counts/°, the mean of the runs' Kᵢ) cannot be right, naming the likely cause, or
// nullopt when it is plausible:
//  - with gyro.counts_per_deg N: |K − N| > tolerance·N refuses K. If K is −N within the
//    tolerance, the axis sign is named; if every run agrees with N once whole wraps of a
//    16-bit counter (2¹⁶ counts) are added back, the counter width is; else both, with N;
//  - without N: a negative K (the axis sign, or a counter read wider than it is), and, where
//    the counter width b is declared, a count beyond ±2^(b−1), which a b-bit counter cannot
//    have counted in one move.
std::optional<std::string> implausible_k(double k, std::span<const KRunFigures> runs,
                                         const StationInputs& station);

}  // namespace gyrocal::analysis::detail
