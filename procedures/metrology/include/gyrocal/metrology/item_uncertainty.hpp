#pragma once
// The uncertainty of one result item (clause 8: a certificate gives each item with its
// measurement uncertainty; ISO/IEC 17025 7.8.4.1). K, E, Cv and Cg have models of their own
// (scale_factor.hpp, uncertainty.hpp, consistency.hpp); Kl, Bs and R carry this one, computed
// from their own data by the analysis.

#include <limits>
#include <string>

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

}  // namespace gyrocal::metrology
