#include "gyrocal/metrology/zero_stability.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "gyrocal/metrology/statistics.hpp"

namespace gyrocal::metrology {

ZeroStabilityResult zero_stability(std::span<const ZeroReading> readings) {
    if (readings.size() < 2) {
        throw std::invalid_argument("7.3: zero stability needs at least two readings");
    }
    const auto [first, last] = std::minmax_element(
        readings.begin(), readings.end(),
        [](const ZeroReading& a, const ZeroReading& b) { return a.t_s < b.t_s; });
    const double span_h = (last->t_s - first->t_s) / kSecondsPerHour;
    if (!(span_h > 0.0)) {
        throw std::invalid_argument("7.3: the readings span no time (T = 0)");
    }
    std::vector<double> m_deg;
    m_deg.reserve(readings.size());
    for (const auto& r : readings) {
        m_deg.push_back(r.reading.deg());
    }
    ZeroStabilityResult result;
    result.span_h = span_h;
    result.readings = readings.size();
    // 7.3: Bs = s(M) / T, Bessel (Decision); 3.3: the range over T beside it.
    result.bs = AngularRate::deg_per_h(bessel_stddev(m_deg) / span_h);
    result.range_based = AngularRate::deg_per_h(range(m_deg) / span_h);
    return result;
}

}  // namespace gyrocal::metrology
