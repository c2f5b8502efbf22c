#pragma once
// A.4.2: the error from a tilt ψ between the gyro's sensitive plane and the table plane.
//
// The optical loop is a circle of radius r in the sensitive plane; seen in the table plane it
// is an ellipse with semi-axes r and r·cos ψ. While the table turns dθ, the sensed angle is
// k·r′(θ)·dθ, r′(θ) = |d/dθ (r cos θ, r cos ψ sin θ)| = r·√(1 − sin²ψ·cos²θ) the speed along the
// ellipse, and k = 360°/C′ with C′ the ellipse's circumference (K is calibrated over a full
// turn, so one turn reads exactly 360°). The error sensed − θ is periodic with period 180°;
// to first order it is −(sin²ψ/8)·sin 2θ rad, an extreme of sin²ψ/8 (0.0785″ for ψ = 0.1°).

#include <vector>

#include "gyrocal/api/units.hpp"

namespace gyrocal::metrology {

struct TiltErrorCurve {
    std::vector<double> table_deg;     // θ, 0 … 360 inclusive
    std::vector<double> error_arcsec;  // sensed(θ) − θ
    double extreme_arcsec = 0.0;       // max |error| over 0°–360°
};

// Integrates numerically (composite Simpson) on `steps` equal intervals of 0°–360°.
// Preconditions: 0 ≤ |ψ| < 90°, steps ≥ 8 and even (std::invalid_argument).
TiltErrorCurve tilt_error_curve(Angle tilt, int steps = 1440);

}  // namespace gyrocal::metrology
