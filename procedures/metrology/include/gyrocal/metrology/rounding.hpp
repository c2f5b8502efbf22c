#pragma once
// Rounding of reported uncertainties (SPEC Appendix A, Decision, after JJF 1059.1 §5.3.8):
// at most two significant digits, rounded up; a model bound rounded up to a stated quantum.

namespace gyrocal::metrology {

// Rounds x > 0 up to `digits` significant digits: 0.14514 → 0.15, 0.2903 → 0.30,
// 0.090000000001 → 0.091. A value already on the grid (to within 1e-9 relative, absorbing
// binary floating-point noise such as 0.1+0.2) is left as it is. Zero stays zero.
double round_up_significant(double x, int digits = 2);

// Rounds x ≥ 0 up to a multiple of quantum: (0.0785, 0.01) → 0.08. Same tolerance rule.
double round_up_to(double x, double quantum);

// The decimal quantum of the last significant digit of a value rounded to `digits`
// significant digits: 0.30 → 0.01, 1.2 → 0.1, 15 → 1.
double last_digit_quantum(double x, int digits = 2);

}  // namespace gyrocal::metrology
