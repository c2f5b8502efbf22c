// Statements of conformity (ILAC-G8:09/2019 4.2, CNAS-GL015): the verdict under a decision
// rule and the probabilities under a normal PDF for the measurand. See conformity.hpp.

#include "gyrocal/metrology/conformity.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrocal::metrology {

namespace {

bool positive_finite(double v) {
    return std::isfinite(v) && v > 0.0;
}

// P(X > x) for X ~ N(m, s²): ½·erfc((x − m)/(s√2)); erfc keeps a small tail accurate where
// 1 − Φ would cancel.
double upper_tail(double x, double m, double s) {
    return 0.5 * std::erfc((x - m) / (s * std::numbers::sqrt2));
}

void check(const MeasuredValue& m, const ToleranceLimits& t) {
    if (!std::isfinite(m.value)) {
        throw std::invalid_argument("conformity: measured value y must be finite");
    }
    if (!positive_finite(m.uc)) {
        throw std::invalid_argument("conformity: u_c must be finite and positive");
    }
    if (!positive_finite(m.expanded)) {
        throw std::invalid_argument(
            "conformity: expanded uncertainty U must be finite and "
            "positive");
    }
    if (!positive_finite(m.k)) {
        throw std::invalid_argument("conformity: coverage factor k must be finite and positive");
    }
    if (!t.lower && !t.upper) {
        throw std::invalid_argument("conformity: tolerance needs a lower or an upper limit");
    }
    if (t.lower && !std::isfinite(*t.lower)) {
        throw std::invalid_argument("conformity: tolerance lower limit must be finite");
    }
    if (t.upper && !std::isfinite(*t.upper)) {
        throw std::invalid_argument("conformity: tolerance upper limit must be finite");
    }
    if (t.lower && t.upper && !(*t.lower < *t.upper)) {
        throw std::invalid_argument(
            "conformity: tolerance lower limit must be below the upper limit");
    }
}

}  // namespace

ToleranceLimits ToleranceLimits::symmetric_mpe(double mpe) {
    if (!positive_finite(mpe)) {
        throw std::invalid_argument("conformity: MPE must be finite and positive");
    }
    return ToleranceLimits{-mpe, mpe};
}

std::string_view to_string(DecisionRule rule) {
    switch (rule) {
        case DecisionRule::simple_acceptance:
            return "simple_acceptance";
        case DecisionRule::guarded_acceptance:
            return "guarded_acceptance";
    }
    return "?";
}

std::string_view decision_rule_statement(DecisionRule rule) {
    switch (rule) {
        case DecisionRule::simple_acceptance:
            return "simple acceptance, guard band w = 0, binary pass/fail "
                   "(ILAC-G8:09/2019 4.2.1; CNAS-GL015)";
        case DecisionRule::guarded_acceptance:
            return "guarded acceptance, guard band w = U, non-binary pass/undecided/fail "
                   "(ILAC-G8:09/2019 4.2.3; CNAS-GL015)";
    }
    return "?";
}

std::string_view to_string(Verdict verdict) {
    switch (verdict) {
        case Verdict::pass:
            return "pass";
        case Verdict::fail:
            return "fail";
        case Verdict::undecided:
            return "undecided";
    }
    return "?";
}

ConformityStatement assess_conformity(const MeasuredValue& measured,
                                      const ToleranceLimits& tolerance, DecisionRule rule) {
    check(measured, tolerance);
    const double y = measured.value;
    const double u = measured.uc;

    ConformityStatement s;
    s.rule = rule;
    // 4.2.1: w = 0; 4.2.3: w = U.
    s.guard_band = rule == DecisionRule::guarded_acceptance ? measured.expanded : 0.0;
    const double w = s.guard_band;
    if (tolerance.lower) {
        s.acceptance_lower = *tolerance.lower + w;
        s.rejection_lower = *tolerance.lower - w;
    }
    if (tolerance.upper) {
        s.acceptance_upper = *tolerance.upper - w;
        s.rejection_upper = *tolerance.upper + w;
    }

    const bool above_lower = !tolerance.lower || y >= *tolerance.lower;
    const bool below_upper = !tolerance.upper || y <= *tolerance.upper;
    s.within_limits = above_lower && below_upper;

    // Boundaries as the header states: the acceptance zone is closed, the rejection zone open.
    const bool accepted = (!s.acceptance_lower || y >= *s.acceptance_lower) &&
                          (!s.acceptance_upper || y <= *s.acceptance_upper);
    const bool rejected = (s.rejection_lower && y < *s.rejection_lower) ||
                          (s.rejection_upper && y > *s.rejection_upper);
    if (accepted) {
        s.verdict = Verdict::pass;
    } else if (rejected) {
        s.verdict = Verdict::fail;
    } else {
        // With w = 0 the two zones meet, so only guarded acceptance comes here.
        s.verdict = Verdict::undecided;
    }

    // p_c under N(y, u_c²), each case written so that a small result comes from normal tails
    // (erfc), never from a difference of numbers near 1.
    const double p_below_tl = tolerance.lower ? upper_tail(y, *tolerance.lower, u) : 0.0;
    const double p_above_tu = tolerance.upper ? upper_tail(*tolerance.upper, y, u) : 0.0;
    double p_c = 0.0;
    if (s.within_limits) {
        p_c = 1.0 - (p_below_tl + p_above_tu);
    } else if (!above_lower) {  // y < TL: P(X ≥ TL) − P(X > TU)
        p_c = upper_tail(*tolerance.lower, y, u) - p_above_tu;
    } else {  // y > TU: P(X ≤ TU) − P(X < TL)
        p_c = upper_tail(y, *tolerance.upper, u) - p_below_tl;
    }
    s.probability_of_conformance = std::clamp(p_c, 0.0, 1.0);
    if (s.verdict == Verdict::pass) {
        // The specific risk of accepting this item: P(X < TL) + P(X > TU).
        s.false_acceptance = p_below_tl + p_above_tu;
    }
    return s;
}

double joint_probability_of_conformance(std::span<const double> values, double uc,
                                        const ToleranceLimits& tolerance) {
    if (values.empty()) {
        throw std::invalid_argument("conformity: the joint probability needs at least one value");
    }
    double p = 1.0;
    for (const double y : values) {
        // The rule and U do not enter p_c; simple acceptance with U = u_c only fills the form.
        p *= assess_conformity({y, uc, uc, 1.0}, tolerance, DecisionRule::simple_acceptance)
                 .probability_of_conformance;
    }
    return p;
}

}  // namespace gyrocal::metrology
