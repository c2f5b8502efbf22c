#pragma once
// Elementary statistics used by several clause 7 items.

#include <optional>
#include <span>

namespace gyrocal::metrology {

// Arithmetic mean. Precondition: values not empty (throws std::invalid_argument).
double mean(std::span<const double> values);

// Experimental standard deviation with Bessel's correction (n − 1), as 7.3 and 7.5 require
// (JJF 1059.1 §4.3.2). Precondition: at least two values.
double bessel_stddev(std::span<const double> values);

// max − min. Precondition: values not empty.
double range(std::span<const double> values);

// Ordinary least-squares straight line y = slope·x + intercept.
struct LinearFit {
    double slope = 0.0;
    double intercept = 0.0;
    // Standard deviation of the residuals about the line, with n − 2 degrees of freedom
    // (0 when there are exactly two points).
    double residual_stddev = 0.0;
};

// Fits y on x. Returns nothing when fewer than two points or all x are equal.
// Precondition: x and y have the same size.
std::optional<LinearFit> fit_line(std::span<const double> x, std::span<const double> y);

}  // namespace gyrocal::metrology
