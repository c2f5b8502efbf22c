#include "gyrocal/metrology/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gyrocal::metrology {

double mean(std::span<const double> values) {
    if (values.empty()) {
        throw std::invalid_argument("mean of no values");
    }
    // Two-pass mean about the first value keeps precision for readings like 359.99999x°.
    const double origin = values.front();
    double sum = 0.0;
    for (double v : values) {
        sum += v - origin;
    }
    return origin + sum / static_cast<double>(values.size());
}

double bessel_stddev(std::span<const double> values) {
    if (values.size() < 2) {
        throw std::invalid_argument("a Bessel standard deviation needs at least two values");
    }
    const double m = mean(values);
    double sum_sq = 0.0;
    for (double v : values) {
        sum_sq += (v - m) * (v - m);
    }
    return std::sqrt(sum_sq / static_cast<double>(values.size() - 1));
}

double range(std::span<const double> values) {
    if (values.empty()) {
        throw std::invalid_argument("range of no values");
    }
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    return *hi - *lo;
}

std::optional<LinearFit> fit_line(std::span<const double> x, std::span<const double> y) {
    if (x.size() != y.size()) {
        throw std::invalid_argument("fit_line: x and y differ in length");
    }
    const std::size_t n = x.size();
    if (n < 2) {
        return std::nullopt;
    }
    const double mx = mean(x);
    const double my = mean(y);
    double sxx = 0.0;
    double sxy = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        sxx += (x[i] - mx) * (x[i] - mx);
        sxy += (x[i] - mx) * (y[i] - my);
    }
    if (sxx <= 0.0) {
        return std::nullopt;
    }
    LinearFit fit;
    fit.slope = sxy / sxx;
    fit.intercept = my - fit.slope * mx;
    if (n > 2) {
        double ss = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double r = y[i] - (fit.slope * x[i] + fit.intercept);
            ss += r * r;
        }
        fit.residual_stddev = std::sqrt(ss / static_cast<double>(n - 2));
    }
    return fit;
}

}  // namespace gyrocal::metrology
