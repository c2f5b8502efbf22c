#include "gyrocal/metrology/rounding.hpp"

#include <cmath>
#include <stdexcept>

namespace gyrocal::metrology {

namespace {
// Binary floating point puts 0.09 a hair above or below the decimal grid; a value within this
// relative distance of a grid line counts as on it, so that rounding up never adds a digit
// the arithmetic did not produce.
constexpr double kGridTolerance = 1e-9;

double decimal_quantum(int exponent) {
    return std::pow(10.0, exponent);
}
}  // namespace

double round_up_to(double x, double quantum) {
    if (!(quantum > 0.0) || !std::isfinite(x) || x < 0.0) {
        throw std::invalid_argument("round_up_to: needs x >= 0 and quantum > 0");
    }
    const double steps = x / quantum;
    const double nearest = std::round(steps);
    double n = std::ceil(steps);
    if (std::abs(steps - nearest) <= kGridTolerance * std::max(1.0, nearest)) {
        n = nearest;
    }
    // Dividing by the integer 1/quantum (0.01 → 100) lands on the closest double to the
    // decimal (15/100 = 0.15) where multiplying by 0.01 would not.
    if (quantum < 1.0) {
        const double inverse = std::round(1.0 / quantum);
        if (std::abs(inverse * quantum - 1.0) < 1e-12) {
            return n / inverse;
        }
    }
    return n * quantum;
}

double round_up_significant(double x, int digits) {
    if (digits < 1) {
        throw std::invalid_argument("round_up_significant: digits must be at least 1");
    }
    if (x == 0.0) {
        return 0.0;
    }
    if (!std::isfinite(x) || x < 0.0) {
        throw std::invalid_argument("round_up_significant: needs a finite x >= 0");
    }
    const int exponent = static_cast<int>(std::floor(std::log10(x)));
    return round_up_to(x, decimal_quantum(exponent - digits + 1));
}

double last_digit_quantum(double x, int digits) {
    const double rounded = round_up_significant(x, digits);
    if (rounded == 0.0) {
        return 0.0;
    }
    const int exponent = static_cast<int>(std::floor(std::log10(rounded) + 1e-12));
    return decimal_quantum(exponent - digits + 1);
}

}  // namespace gyrocal::metrology
