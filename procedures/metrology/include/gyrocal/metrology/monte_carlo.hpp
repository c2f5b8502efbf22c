#pragma once
// Propagation of distributions by a Monte Carlo method (JCGM 101:2008, GUM Supplement 1;
// JJF 1059.2) for an additive budget Δ = Σ cᵢ·Xᵢ, such as Appendix A's Δ = θψ + θz + θE − p,
// and the validation of the GUM result against it (JCGM 101 clause 8). Pure functions, no I/O.
//
// The inputs. A budget carries no estimates, only the spread of each error, so every Xᵢ is
// centred on zero and the output is the error about the measured value (its GUM estimate is 0):
//   Type B, uniform     U(−a, a)                                   JCGM 101 6.4.2
//   Type B, triangular  symmetric on (−a, a)                       JCGM 101 6.4.4
//   Type B, u_shaped    arcsine on (−a, a)                         JCGM 101 6.4.6
//   Type B, normal      N(0, a²): a is already a standard deviation JCGM 101 6.4.7
//   Type A, ν finite    s·t_ν, s = u(xᵢ) (= half_width)             JCGM 101 6.4.9
//   Type A, ν = ∞       N(0, s²)
// A Type B bound is taken as exact: its dof only matters to Welch–Satterthwaite.
// The Type A scale: JCGM 101 6.4.9.7 gives s/√n for the mean of n observations; here the
// quantity is a single observation (Appendix A's u(r) is R itself), so the scale is s. The
// standard deviation of s·t_ν is s·√(ν/(ν−2)) for ν > 2, larger than the GUM's s: that is the
// point of the method, not an error. For ν ≤ 2 it has no variance, so u(y) and the stopping
// rule of 7.9.4 are undefined: such a component is refused (7.5 asks for 10 repeats, ν = 9).
//
// Random numbers. A seeded std::mt19937_64 (its output sequence is fixed by the standard) and
// transforms written here, because the standard library distributions differ between
// implementations: uniforms from the top 53 bits of each word, normals by Marsaglia's polar
// method, the arcsine from a point in the unit disc, χ² via Marsaglia–Tsang gamma. The
// uniform stream is therefore identical everywhere; the transforms use only +, ×, ÷, √ (exact
// in IEEE 754) and std::log, whose last bit may differ between maths libraries, so
// another platform reproduces a seed's result to rounding, and the same binary bit for bit.
//
// Cost. The final results come from all M·h trials (JCGM 101 7.9.4 h), so every trial is kept:
// 8 bytes each, at most 80 MB at the cap of 10⁷ trials (the vector's geometric growth may
// briefly hold up to twice that). The cap does not depend on the inputs.

#include <cstddef>
#include <cstdint>

#include "gyrocal/metrology/uncertainty.hpp"

namespace gyrocal::metrology {

// Input-independent limit on the number of trials of the adaptive procedure.
inline constexpr std::size_t kMonteCarloTrialCap = 10'000'000;

struct MonteCarloOptions {
    double probability = 0.95;  // p of the coverage intervals
    // A fixed default seed: the same budget gives the same certificate figures every run.
    std::uint64_t seed = 0x6779726f63616cULL;  // "gyrocal"
    int significant_digits = 2;                // n_dig of u(y) (JCGM 101 7.9.2)
    // The adaptive procedure stops when 2s ≤ tolerance_scale·δ. 1 is JCGM 101 7.9.4; a run
    // meant to validate the GUM should be markedly tighter (JCGM 101 8.2 suggests δ/5: 0.2).
    double tolerance_scale = 1.0;
    std::size_t max_trials = kMonteCarloTrialCap;  // at most kMonteCarloTrialCap
};

struct CoverageInterval {
    double low = 0.0;
    double high = 0.0;
    double length() const { return high - low; }
    double half_width() const { return 0.5 * (high - low); }
};

struct MonteCarloResult {
    double estimate = 0.0;              // y: mean of all trials (JCGM 101 7.6)
    double standard_uncertainty = 0.0;  // u(y): their standard deviation, M − 1 (7.6)
    double probability = 0.95;
    CoverageInterval symmetric;  // probabilistically symmetric: [y_(r), y_(r+q)] (7.7.2)
    // The half-width of the interval centred on the estimate ŷ that holds the fraction p of
    // the trials: the q-th smallest |Δ − ŷ|, ŷ = 0 the GUM estimate in the budget's
    // zero-centred frame. It is what "value ± U" states (issue 23.3), and it is in the stopping
    // rule, so it is the Monte Carlo's U: unlike max(−y_low, y_high) it does not pick the
    // noisier of two endpoints, and both tails feed it.
    double centred_half_width = 0.0;
    // Shortest of all [y_(r), y_(r+q)] (7.7.2). Not in the stopping rule (for a flat-topped
    // PDF it is not unique and wanders however many trials are run): its endpoints' batch
    // averages are checked against the same 2s ≤ δ when the run stops, and only when both pass
    // is `shortest_converged` true; otherwise the interval is no result and is not reported.
    CoverageInterval shortest;
    bool shortest_converged = false;
    std::uint64_t seed = 0;
    std::size_t trials = 0;      // M·h
    std::size_t batch_size = 0;  // M = max(⌈100/(1 − p)⌉, 10⁴) (7.9.4 a)
    std::size_t batches = 0;     // h
    bool converged = false;      // false: stopped at max_trials before 2s ≤ tolerance
    double tolerance = 0.0;      // δ of u(y) at the last batch (7.9.2), times tolerance_scale
};

// JCGM 101 7.9.2: u expressed to n_dig significant digits as c·10^l (c an n_dig-digit
// integer); δ = ½·10^l. 0.1451 → 0.15 = 15·10⁻² → 0.005. Preconditions: u > 0, n_dig ≥ 1.
double numerical_tolerance(double u, int significant_digits = 2);

// The adaptive Monte Carlo procedure of JCGM 101 7.9.4 on Δ = Σ cᵢ·Xᵢ: batches of M trials
// until twice the standard deviation of the average of the h batch values of each of y, u(y),
// the two endpoints of the probabilistically symmetric interval and the centred half-width
// is at most the tolerance. The shortest interval is not in the criterion: for a flat-topped
// PDF (a single uniform) it is not unique and its endpoints wander however many trials are
// run; `shortest_converged` says whether it met the criterion anyway. Throws
// std::invalid_argument for an empty budget, zero combined uncertainty, a component with a
// non-finite or negative half-width, a non-finite sensitivity, a Type A dof ≤ 2, p outside
// (0, 1), n_dig < 1, tolerance_scale ≤ 0, or max_trials above the cap or below two batches.
MonteCarloResult propagate_monte_carlo(const UncertaintyBudget& budget,
                                       const MonteCarloOptions& options = {});

enum class IntervalKind { probabilistically_symmetric, shortest };

struct GumValidation {
    IntervalKind compared = IntervalKind::probabilistically_symmetric;
    double d_low = 0.0;      // |y − U_p − y_low|
    double d_high = 0.0;     // |y + U_p − y_high|
    double tolerance = 0.0;  // δ from the GUM's u_c (7.9.2)
    bool validated = false;  // d_low ≤ δ and d_high ≤ δ and the MC converged
};

// JCGM 101 8.1: the GUM interval y ± U_p is validated when both endpoints lie within δ of the
// Monte Carlo ones. y is the GUM estimate in the Monte Carlo's frame (0 for a budget of
// zero-centred errors). δ comes from the GUM's u_c with n_dig digits (8.1.3). The default
// compares the probabilistically symmetric interval: the GUM interval is symmetric about y
// by construction, and a budget of symmetric inputs through an additive model has a symmetric
// PDF, for which the two MC intervals coincide as M grows (and the shortest is not unique
// when the PDF has a flat top). Throws std::invalid_argument for a non-finite y, u_c ≤ 0 or
// U < 0.
GumValidation validate_gum(double y, const ExpandedUncertainty& gum, const MonteCarloResult& mc,
                           IntervalKind compared = IntervalKind::probabilistically_symmetric,
                           int significant_digits = 2);

}  // namespace gyrocal::metrology
