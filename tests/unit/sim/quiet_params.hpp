#pragma once
// Simulator parameters with every error switched off, so a test can switch on the one
// effect it checks and compare against its closed form.

#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim::test {

inline SimParams quiet_params() {
    SimParams p;
    p.seed = 7;
    p.turntable.positioning_error_arcsec = 0.0;
    p.turntable.rate_error = 0.0;
    p.gyro.scale_factor_error_ppm = 0.0;
    p.gyro.nonlinearity_arcsec = 0.0;
    p.gyro.bias_deg_h = 0.0;
    p.gyro.bias_instability_deg_h = 0.0;
    p.gyro.arw_deg_rt_h = 0.0;
    p.gyro.tilt_deg = 0.0;
    p.gyro.wobble_arcsec = 0.0;
    p.gyro.rate_error_ppm_per_100dps = 0.0;
    p.gyro.compensation.mode = EarthCompensation::Mode::none;
    p.site.earth_rotation = false;
    return p;
}

}  // namespace gyrocal::sim::test
