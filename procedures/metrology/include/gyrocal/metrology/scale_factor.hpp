#pragma once
// 7.1 scale factor K and 7.2 scale-factor linearity Kl.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "gyrocal/api/units.hpp"
#include "gyrocal/metrology/item_uncertainty.hpp"
#include "gyrocal/metrology/statistics.hpp"

namespace gyrocal::metrology {

// One 7.1 run: the table turned `displacement` from its zero, and the gyro counted `counts`
// pulses from the same zero; `elapsed_s` is the time from the zero to the count's latch.
struct ScaleFactorRun {
    Angle displacement;
    double counts = 0.0;  // may be a mean of latched counts, with its fraction
    double elapsed_s = 0.0;
};

// The count Cᵢ is the difference of two latched readings of a whole-count counter (the zero
// and the reading), each uniform within ±0.5 count: u(Cᵢ) = √(2·0.5²/3) = 1/√6 ≈ 0.408 count.
// Averaging the reading's latches does not shrink it: at rest they sit on one pulse edge.
inline constexpr double kCountResolutionU = 0.40824829046386302;  // 1/√6

struct ScaleFactorResult {
    double k = 0.0;           // K = mean of Kᵢ, counts/° (7.1, Decision)
    std::vector<double> k_i;  // Kᵢ = Cᵢ / θᵢ for each run, in input order
    // u(Kᵢ) = u(Cᵢ)/|θᵢ| from the count resolution (issue 11.7), counts/°, and u(K) of the
    // mean, √(Σ u(Kᵢ)²)/n (the resolutions of the runs are independent).
    std::vector<double> u_k_i;
    double u_k = 0.0;
    std::optional<LinearFit>
        lsq;  // supplementary: least-squares line of C on θ (slope in counts/°)
    // Kl = (max Kᵢ − min Kᵢ) / K × 100 % (7.2); absent with fewer than two runs.
    std::optional<double> linearity_percent;
    std::optional<ItemUncertainty> u_linearity;  // of Kl, in % (issue 23.4)
    bool earth_rate_corrected = false;
};

// Computes K from the runs. With `earth_rate_on_axis`, each run's angle in inertial space,
// θᵢ + Ω·tᵢ, is the divisor (the count measures inertial rotation; at 40° N an 8 s run holds
// 77″ of Earth rotation, 60 ppm of 360°). Preconditions: at least one run, every
// displacement (after correction) non-zero; otherwise std::invalid_argument.
ScaleFactorResult scale_factor(std::span<const ScaleFactorRun> runs,
                               std::optional<AngularRate> earth_rate_on_axis = std::nullopt);

// 7.2: Kl = (max Kᵢ − min Kᵢ) / K × 100 %. Preconditions: at least two Kᵢ, K ≠ 0.
double scale_factor_linearity_percent(std::span<const double> k_i, double k);

}  // namespace gyrocal::metrology
