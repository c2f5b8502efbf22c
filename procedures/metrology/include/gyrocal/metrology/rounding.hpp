#pragma once
// Rounding of reported uncertainties (SPEC Appendix A, Decision, after JJF 1059.1 §5.3.8):
// at most two significant digits, rounded up; a model bound rounded up to a stated quantum.

namespace gyrocal::metrology {

// Rounds x > 0 up to `digits` significant digits: 0.14514 → 0.15, 0.2903 → 0.30,
// 0.0901 → 0.091. A value within a relative 10⁻⁹ of a grid line counts as on it and is left
// there: that absorbs binary floating-point noise (0.1·0.9 = 0.09000000000000001 stays 0.09)
// without swallowing any real digit. Zero stays zero.
double round_up_significant(double x, int digits = 2);

// Rounds x ≥ 0 up to a multiple of quantum: (0.0785, 0.01) → 0.08. Same tolerance rule.
double round_up_to(double x, double quantum);

// The decimal quantum of the last significant digit of a value rounded to `digits`
// significant digits: 0.30 → 0.01, 1.2 → 0.1, 15 → 1.
double last_digit_quantum(double x, int digits = 2);

}  // namespace gyrocal::metrology
