#pragma once
// The uncertainty of one result item (clause 8: a certificate gives each item with its
// measurement uncertainty; ISO/IEC 17025 7.8.4.1). K, E, Cv and Cg have models of their own
// (scale_factor.hpp, uncertainty.hpp, consistency.hpp); Kl, Bs and R carry this one, computed
// from their own data by the analysis (issue 23.4). Each model is a small budget combined by
// the law of propagation for uncorrelated inputs (JJF 1059.1 §4.4.2) and expanded by the
// coverage in use: a fixed k, or k = t95(⌊ν_eff⌋) by Welch–Satterthwaite (§4.5.3.3).

#include <cstddef>
#include <limits>
#include <span>
#include <string>

#include "gyrocal/metrology/uncertainty.hpp"

namespace gyrocal::metrology {

struct ItemUncertainty {
    double u = 0.0;  // standard uncertainty, in the item's unit, unrounded
    double k = 2.0;  // coverage factor (2, or t_95(ν_eff) where Welch–Satterthwaite is asked)
    double expanded = 0.0;  // U = k·u, unrounded (reported rounded up to two digits)
    double nu_eff = std::numeric_limits<double>::infinity();
    // One sentence a customer reads: what the uncertainty covers (docs/metrology.md and the
    // certificate).
    std::string model;
};

// The budget's u_c, k, U and ν_eff under `coverage`, with `model` as the sentence.
ItemUncertainty item_uncertainty(const UncertaintyBudget& budget, const Coverage& coverage,
                                 std::string model);

// Kl = 100·(K_max − K_min)/K (7.2), K the mean of the n Kᵢ. Each Kᵢ = Cᵢ/θᵢ carries the
// count resolution, u(Cᵢ)/|θᵢ| (u_k_i, from scale_factor), and the table's positioning at the
// stop, Kᵢ·u(θᵢ)/|θᵢ| with u(θᵢ) = MPE/√3 (clause 6.1, uniform; as u(p) of Appendix A). The
// runs are independent, so u(Kl)² = Σⱼ (cⱼ·u(Kⱼ))² with cⱼ = ∂Kl/∂Kⱼ =
// 100·([j = max] − [j = min])/K − Kl/(n·K); ν = ∞ (Type B). Preconditions: k_i, u_k_i and
// theta_deg of one size ≥ 2, K ≠ 0, θᵢ ≠ 0 (std::invalid_argument).
ItemUncertainty linearity_uncertainty(std::span<const double> k_i, std::span<const double> u_k_i,
                                      std::span<const double> theta_deg, double table_mpe_arcsec,
                                      const Coverage& coverage);

// Bs = s/T (7.3), s the Bessel standard deviation of n readings over T hours. u(s) of a Bessel
// s of normal readings is s/√(2(n − 1)) with ν = n − 1 (JJF 1059.1 §4.3.2, GUM E.4.3), and the
// readings' resolution δ (one count, 1/K degrees) adds a uniform error within ±δ/2 to each
// reading, which moves s by at most s(ε), E[s(ε)²] = δ²/12: u = δ/√12, ν = ∞. Both are
// divided by T (its timer error is negligible). resolution_deg = 0 leaves that term out.
// Preconditions: bs_deg_h ≥ 0, span_h > 0, readings ≥ 2, resolution_deg ≥ 0.
ItemUncertainty zero_stability_uncertainty(double bs_deg_h, double span_h, std::size_t readings,
                                           double resolution_deg, const Coverage& coverage);

// R = max Rᵢ (7.5), Rᵢ the Bessel s of nᵢ repeats: u(R) = u(R_worst) = R/√(2ν), ν = n_worst − 1
// (JJF 1059.1 §4.3.2, GUM E.4.3), the worst point's own degrees of freedom (the maximum's
// upward selection bias is not corrected). Preconditions: r ≥ 0, repeats ≥ 2.
ItemUncertainty repeatability_uncertainty(double r_arcsec, std::size_t repeats,
                                          const Coverage& coverage);

}  // namespace gyrocal::metrology
