#pragma once
// Evaluation of measurement uncertainty after JJF 1059.1 (the Chinese GUM): a budget of
// standard-uncertainty components, combined by the law of propagation for uncorrelated
// inputs, and expanded with a coverage factor k.

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gyrocal::metrology {

enum class EvaluationType { A, B };
std::string_view to_string(EvaluationType type);

// Assumed distribution of a Type B input, fixing the divisor from half-width to standard
// uncertainty (JJF 1059.1 §4.3.3.4, table 2).
enum class Distribution {
    normal,      // the value is already a standard uncertainty: divisor 1
    uniform,     // rectangular: √3
    triangular,  // √6
    u_shaped,    // arcsine: √2
};
std::string_view to_string(Distribution distribution);
double divisor(Distribution distribution);

inline constexpr double kInfiniteDof = std::numeric_limits<double>::infinity();

struct UncertaintyComponent {
    std::string name;    // "u(p)"
    std::string source;  // "turntable positioning, MPE ±0.10″"
    EvaluationType type = EvaluationType::B;
    Distribution distribution = Distribution::normal;
    double half_width = 0.0;    // a: the bound (Type B) or the standard deviation (Type A)
    double sensitivity = 1.0;   // cᵢ
    double dof = kInfiniteDof;  // νᵢ: n − 1 for Type A, ∞ for a Type B bound taken as exact

    double divisor() const { return metrology::divisor(distribution); }
    double standard_uncertainty() const { return half_width / divisor(); }  // u(xᵢ)
    double contribution() const;                                            // |cᵢ|·u(xᵢ)
};

struct UncertaintyBudget {
    std::string measurand;  // "angular position deviation E"
    std::string unit;       // "arcsec"
    std::vector<UncertaintyComponent> components;

    // u_c = √(Σ (cᵢ·u(xᵢ))²), uncorrelated inputs (JJF 1059.1 §4.4.2).
    double combined() const;
    // Welch–Satterthwaite: ν_eff = u_c⁴ / Σ ((cᵢ·uᵢ)⁴ / νᵢ) (JJF 1059.1 §4.5.3.3); ∞ when
    // every component has infinite degrees of freedom.
    double effective_dof() const;
};

// How the coverage factor is chosen.
struct Coverage {
    enum class Method { fixed_k, welch_satterthwaite };
    Method method = Method::fixed_k;
    double k = 2.0;             // for fixed_k
    double probability = 0.95;  // for welch_satterthwaite: k = t_p(⌊ν_eff⌋) (GUM G.4.1)

    static Coverage fixed(double k_value) { return Coverage{Method::fixed_k, k_value, 0.95}; }
    static Coverage welch(double p = 0.95) { return Coverage{Method::welch_satterthwaite, 0, p}; }
};

struct ExpandedUncertainty {
    double uc = 0.0;          // combined standard uncertainty
    double k = 2.0;           // coverage factor used
    double u_expanded = 0.0;  // U = k·u_c
    double nu_eff = kInfiniteDof;
    Coverage::Method method = Coverage::Method::fixed_k;
    std::optional<double> probability;  // set when k came from Student's t
};

ExpandedUncertainty expand(const UncertaintyBudget& budget, Coverage coverage = {});

// Two-sided Student's t quantile: the k with P(|t_ν| ≤ k) = p. ν may be non-integer (as
// ν_eff is) or infinite (the normal quantile). Preconditions: 0 < p < 1, ν ≥ 1.
double student_t_coverage_factor(double p, double nu);

}  // namespace gyrocal::metrology
