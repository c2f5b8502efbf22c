#include "gyrocal/metrology/tilt_model.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gyrocal::metrology {

TiltErrorCurve tilt_error_curve(Angle tilt, int steps) {
    if (!(std::abs(tilt.deg()) < 90.0)) {
        throw std::invalid_argument("A.4.2: tilt must be below 90°");
    }
    if (steps < 8 || steps % 2 != 0) {
        throw std::invalid_argument("A.4.2: steps must be even and at least 8");
    }
    if (tilt.deg() == 0.0) {
        // No tilt, no error: exactly zero, not the rounding noise of an integral of 1, which
        // would otherwise round up into a 0.01″ Appendix A component.
        TiltErrorCurve flat;
        for (int j = 0; j <= steps; ++j) {
            flat.table_deg.push_back(360.0 * j / steps);
            flat.error_arcsec.push_back(0.0);
        }
        return flat;
    }
    const double sin_psi = std::sin(tilt.rad());
    const double sin2 = sin_psi * sin_psi;
    // r′(θ)/r: speed along the projected ellipse (cos θ, cos ψ·sin θ) per radian of table turn.
    const auto speed = [sin2](double theta) {
        const double c = std::cos(theta);
        return std::sqrt(1.0 - sin2 * c * c);
    };

    const auto n = static_cast<std::size_t>(steps);
    const double h = 2.0 * std::numbers::pi / static_cast<double>(steps);
    // Cumulative arc length at each node; Simpson's rule on each interval with its midpoint
    // (composite Simpson on the half-step grid), so every node gets its own value.
    std::vector<double> arc(n + 1, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
        const double a = static_cast<double>(j) * h;
        arc[j + 1] = arc[j] + h / 6.0 * (speed(a) + 4.0 * speed(a + h / 2.0) + speed(a + h));
    }
    const double circumference = arc[n];  // C′/r

    TiltErrorCurve curve;
    curve.table_deg.reserve(n + 1);
    curve.error_arcsec.reserve(n + 1);
    for (std::size_t j = 0; j <= n; ++j) {
        const double theta = static_cast<double>(j) * h;
        // k = 2π / C′: one full turn senses exactly 2π.
        const double sensed = 2.0 * std::numbers::pi * arc[j] / circumference;
        const double error = Angle::radians(sensed - theta).arcsec();
        curve.table_deg.push_back(Angle::radians(theta).deg());
        curve.error_arcsec.push_back(error);
        curve.extreme_arcsec = std::max(curve.extreme_arcsec, std::abs(error));
    }
    return curve;
}

}  // namespace gyrocal::metrology
