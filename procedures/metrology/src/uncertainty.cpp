#include "gyrocal/metrology/uncertainty.hpp"

#include <cmath>
#include <stdexcept>

namespace gyrocal::metrology {

std::string_view to_string(EvaluationType type) {
    return type == EvaluationType::A ? "A" : "B";
}

std::string_view to_string(Distribution distribution) {
    switch (distribution) {
        case Distribution::normal:
            return "normal";
        case Distribution::uniform:
            return "uniform";
        case Distribution::triangular:
            return "triangular";
        case Distribution::u_shaped:
            return "u-shaped";
    }
    return "?";
}

double divisor(Distribution distribution) {
    switch (distribution) {
        case Distribution::normal:
            return 1.0;
        case Distribution::uniform:
            return std::sqrt(3.0);
        case Distribution::triangular:
            return std::sqrt(6.0);
        case Distribution::u_shaped:
            return std::sqrt(2.0);
    }
    return 1.0;
}

double UncertaintyComponent::contribution() const {
    return std::abs(sensitivity) * standard_uncertainty();
}

double UncertaintyBudget::combined() const {
    // Law of propagation for uncorrelated inputs: u_c² = Σ (cᵢ·u(xᵢ))².
    double sum_sq = 0.0;
    for (const auto& c : components) {
        const double ui = c.contribution();
        sum_sq += ui * ui;
    }
    return std::sqrt(sum_sq);
}

double UncertaintyBudget::effective_dof() const {
    // Welch–Satterthwaite: ν_eff = u_c⁴ / Σ uᵢ⁴/νᵢ; components with νᵢ = ∞ add nothing.
    double denom = 0.0;
    for (const auto& c : components) {
        if (std::isfinite(c.dof)) {
            if (!(c.dof > 0.0)) {
                throw std::invalid_argument("component " + c.name +
                                            " has non-positive degrees of freedom");
            }
            const double ui = c.contribution();
            denom += ui * ui * ui * ui / c.dof;
        }
    }
    if (denom == 0.0) {
        return kInfiniteDof;
    }
    const double uc = combined();
    return uc * uc * uc * uc / denom;
}

ExpandedUncertainty expand(const UncertaintyBudget& budget, Coverage coverage) {
    ExpandedUncertainty out;
    out.uc = budget.combined();
    out.nu_eff = budget.effective_dof();
    out.method = coverage.method;
    if (coverage.method == Coverage::Method::fixed_k) {
        if (!(coverage.k > 0.0)) {
            throw std::invalid_argument("coverage factor k must be positive");
        }
        out.k = coverage.k;
    } else {
        // k_p = t_p(ν_eff), with ν_eff truncated to the next lower integer as GUM G.4.1 and
        // JJF 1059.1 direct (a non-integer ν_eff would give a slightly smaller k).
        const double nu =
            std::isfinite(out.nu_eff) ? std::max(std::floor(out.nu_eff), 1.0) : out.nu_eff;
        out.k = student_t_coverage_factor(coverage.probability, nu);
        out.probability = coverage.probability;
    }
    out.u_expanded = out.k * out.uc;
    return out;
}

}  // namespace gyrocal::metrology
