#include "gyrocal/sim/random.hpp"

#include <cmath>
#include <numbers>

namespace gyrocal::sim {

double CounterRng::uniform(Stream s, std::uint64_t n, std::uint64_t k) const {
    // The top 53 bits give every double in [0, 1) on a 2⁻⁵³ grid.
    return static_cast<double>(bits(s, n, k) >> 11U) * 0x1.0p-53;
}

double CounterRng::symmetric(Stream s, std::uint64_t n, double a) const {
    return (2.0 * uniform(s, n) - 1.0) * a;
}

double CounterRng::normal(Stream s, std::uint64_t n) const {
    const double u1 = 1.0 - uniform(s, n, 1);  // (0, 1]: log is finite
    const double u2 = uniform(s, n, 2);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace gyrocal::sim
