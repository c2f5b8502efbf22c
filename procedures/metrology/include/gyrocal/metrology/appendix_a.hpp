#pragma once
// Appendix A: the uncertainty budget of the angular position deviation E.
// Model (Decision): Δ = θψ + θz + θE − p, every sensitivity coefficient ±1.

#include <cstddef>

#include "gyrocal/metrology/uncertainty.hpp"

namespace gyrocal::metrology {

struct AppendixAInputs {
    // Type B, from the station: turntable positioning MPE (±, arcsec; clause 6.1: 0.10″),
    double table_mpe_arcsec = 0.10;
    // the tilt ψ between sensitive plane and table plane (degrees; A.4.2: 0.1°),
    double tilt_deg = 0.1;
    // the gyro's bias stability bound (°/h; A.4.3: 0.005 °/h),
    double drift_deg_h = 0.005;
    // and the longest time from a run's start to its reading (s; Appendix A: 0.5 min).
    double max_read_delay_s = 30.0;
    // Type A, from the session: R of 7.5 (arcsec), and the number of repeats behind it.
    double repeatability_arcsec = 0.0;
    std::size_t repeats = 10;
};

// The four components of Appendix A, in its order:
//   u(p)  = MPE/√3                          table positioning, uniform
//   u(θψ) = ⌈tilt extreme(ψ)⌉₀.₀₁″ / √3     A.4.2 model bound rounded up to 0.01″, uniform
//   u(θz) = drift·delay / √3                zero drift over the read delay, uniform
//   u(r)  = R, ν = repeats − 1              repeatability of a single observation, Type A
// Preconditions: every input finite and ≥ 0, MPE and delay > 0, repeats ≥ 2.
UncertaintyBudget appendix_a_budget(const AppendixAInputs& inputs);

}  // namespace gyrocal::metrology
