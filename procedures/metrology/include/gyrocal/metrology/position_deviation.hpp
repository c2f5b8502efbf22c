#pragma once
// 7.4 angular position deviation E and 7.5 repeatability R.

#include <optional>
#include <span>
#include <vector>

#include "gyrocal/api/units.hpp"
#include "gyrocal/metrology/item_uncertainty.hpp"

namespace gyrocal::metrology {

// One calibration point of a 7.4 sequence: the nominal stop angle, the standard's (table's)
// reading Sᵢ and the gyro's reading Mᵢ there.
struct CalibrationPoint {
    Angle nominal;
    Angle standard;
    Angle gyro;
};

struct PointDeviation {
    Angle nominal;
    Angle deviation;  // Eᵢ = Mᵢ − Sᵢ
};

struct DeviationResult {
    Angle e;                             // 7.4: E = ± max |Eᵢ|; this is the magnitude max |Eᵢ|
    Angle signed_extreme;                // the Eᵢ of largest magnitude, with its sign
    std::vector<PointDeviation> points;  // in input order
};

// Precondition: at least one point (std::invalid_argument).
DeviationResult angular_position_deviation(std::span<const CalibrationPoint> points);

// Deviations Eᵢ,ⱼ of one calibration point over the repeats j.
struct PointRepeats {
    Angle nominal;
    std::vector<Angle> deviations;
};

struct PointRepeatability {
    Angle nominal;
    Angle r;  // Rᵢ = s(Eᵢ,₁ … Eᵢ,ₙ), Bessel
    std::size_t repeats = 0;
};

struct RepeatabilityResult {
    Angle r;  // 7.5: R = max Rᵢ
    std::vector<PointRepeatability> points;
    std::size_t min_repeats = 0;  // fewest repeats at any point: Type A degrees of freedom + 1
    // Supplementary (issue 11.7): the pooled standard deviation over every point,
    // s_p = √(Σ(nᵢ − 1)·Rᵢ² / Σ(nᵢ − 1)), with ν = Σ(nᵢ − 1), shown beside max Rᵢ.
    Angle pooled;
    std::size_t pooled_dof = 0;
    std::optional<ItemUncertainty> u_r;  // of R, in ″ (issue 23.4)
};

// Preconditions: at least one point, each with at least two repeats (std::invalid_argument).
RepeatabilityResult repeatability(std::span<const PointRepeats> points);

}  // namespace gyrocal::metrology
