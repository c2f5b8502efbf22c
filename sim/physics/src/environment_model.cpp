#include "gyrocal/sim/environment_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gyrocal::sim {

double Excursion::at(double t) const {
    const double x = t - start_s;
    if (x <= 0.0) {
        return 0.0;
    }
    const double up = ramp_s > 0.0 ? std::min(1.0, x / ramp_s) : 1.0;
    const double after = x - ramp_s - hold_s;
    const double down = after <= 0.0   ? 1.0
                        : ramp_s > 0.0 ? std::max(0.0, 1.0 - after / ramp_s)
                                       : 0.0;
    return delta * std::min(up, down);
}

double EnvironmentModel::temperature_c(double t) const {
    double v = params_.temperature_c + params_.temperature_drift_c_h * t / 3600.0;
    if (params_.temperature_swing_period_s > 0.0) {
        v += params_.temperature_swing_c *
             std::sin(2.0 * std::numbers::pi * t / params_.temperature_swing_period_s);
    }
    for (const auto& e : temperature_) {
        v += e.at(t);
    }
    return v;
}

double EnvironmentModel::humidity_pct(double t) const {
    double v = params_.humidity_pct + params_.humidity_drift_pct_h * t / 3600.0;
    for (const auto& e : humidity_) {
        v += e.at(t);
    }
    return std::clamp(v, 0.0, 100.0);
}

}  // namespace gyrocal::sim
