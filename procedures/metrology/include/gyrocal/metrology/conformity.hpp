#pragma once
// Statements of conformity with a specification: decision rules after ILAC-G8:09/2019 (which
// CNAS-GL015 adopts), with the measured value's uncertainty from JJF 1059.1. Pure functions,
// no I/O.
//
// Assumption: the measurand's PDF given the measurement is normal, N(y, u_c²) (JCGM 106:2012
// treats this case). The probability that the true value conforms is then
//   p_c = Φ((TU − y)/u_c) − Φ((TL − y)/u_c),
// and at a pass the probability of false acceptance (the specific risk) is 1 − p_c.
//
// Boundaries. Conformity itself is inclusive (|E| ≤ MPE: a value at a limit conforms). A
// decided outcome needs the whole interval y ± w on one side, counted inclusively for pass:
//   pass       TL + w ≤ y ≤ TU − w      (y ± w within the closed tolerance zone)
//   fail       y < TL − w or y > TU + w (y ± w wholly outside it; touching TL or TU is not)
//   undecided  otherwise (guarded acceptance only)
// So y exactly at TU − U passes, and y exactly at TU + U is undecided.

#include <optional>
#include <span>
#include <string_view>

namespace gyrocal::metrology {

// The tolerance zone [TL, TU]; either limit may be absent (a one-sided specification), not
// both.
struct ToleranceLimits {
    std::optional<double> lower;  // TL
    std::optional<double> upper;  // TU

    // A maximum permissible error: |value| ≤ mpe, i.e. [−mpe, +mpe]. Throws
    // std::invalid_argument unless mpe is finite and positive.
    static ToleranceLimits symmetric_mpe(double mpe);
};

enum class DecisionRule {
    // ILAC-G8:09/2019 4.2.1, binary, guard band w = 0 ("shared risk"): pass when y lies
    // within the limits; the specific risk at a limit is up to 50 %.
    simple_acceptance,
    // ILAC-G8:09/2019 4.2.3, non-binary, guard band w = U: pass, fail, or undecided (ILAC's
    // conditional pass or conditional fail, told apart by ConformityStatement::within_limits).
    guarded_acceptance,
};
std::string_view to_string(DecisionRule rule);  // "simple_acceptance", "guarded_acceptance"
// The rule as a certificate states it, with its reference.
std::string_view decision_rule_statement(DecisionRule rule);

enum class Verdict { pass, fail, undecided };
std::string_view to_string(Verdict verdict);  // "pass", "fail", "undecided"

struct MeasuredValue {
    double value = 0.0;  // y
    double uc = 0.0;     // u_c > 0: the standard deviation of the measurand's PDF
    // U > 0: the guard band of guarded acceptance. Taken as given, not recomputed as k·u_c:
    // a certificate's U is rounded up (JJF 1059.1 §5.3.8), and the band is the stated U.
    double expanded = 0.0;
    double k = 2.0;  // the coverage factor behind U, carried for the statement
};

struct ConformityStatement {
    DecisionRule rule = DecisionRule::simple_acceptance;
    Verdict verdict = Verdict::fail;
    // y within [TL, TU]: an undecided verdict is then ILAC-G8's conditional pass, else its
    // conditional fail.
    bool within_limits = false;
    double guard_band = 0.0;  // w: 0 or U
    // Acceptance zone [TL + w, TU − w] (empty when TU − TL < 2w: nothing can pass) and the
    // limits beyond which the verdict is fail, TL − w and TU + w; absent with their limit.
    std::optional<double> acceptance_lower;
    std::optional<double> acceptance_upper;
    std::optional<double> rejection_lower;
    std::optional<double> rejection_upper;
    double probability_of_conformance = 0.0;  // p_c, for any verdict
    std::optional<double> false_acceptance;   // 1 − p_c, given only when the verdict is pass
};

// Throws std::invalid_argument, naming the field, for a non-finite y, u_c ≤ 0, U ≤ 0 or k ≤ 0
// (or NaN), no limit at all, a non-finite limit, or TL ≥ TU.
ConformityStatement assess_conformity(const MeasuredValue& measured,
                                      const ToleranceLimits& tolerance, DecisionRule rule);

// The probability that every one of several values conforms at once (issue 23.7: all the
// points Eᵢ of 7.4 against ±MPE, not only the extreme one). Each value's PDF is N(yᵢ, u_c²)
// with the one u_c of the item, and the values are taken as independent, so
//   p = Πᵢ p_c,i,  p_c,i = Φ((TU − yᵢ)/u_c) − Φ((TL − yᵢ)/u_c)
// (a point's repeatability, drift and stop positioning are its own; the tilt term, a function
// of the angle, is the part this neglects). Throws std::invalid_argument for no values, and
// as assess_conformity for a bad value, u_c or limit.
double joint_probability_of_conformance(std::span<const double> values, double uc,
                                        const ToleranceLimits& tolerance);

}  // namespace gyrocal::metrology
