#include "gyrocal/sim/environment_model.hpp"

#include <gtest/gtest.h>

namespace gyrocal::sim {
namespace {

TEST(EnvironmentModel, DriftsLinearly) {
    EnvironmentParams p;
    p.temperature_c = 20.0;
    p.temperature_drift_c_h = 0.05;
    p.temperature_swing_c = 0.0;
    p.humidity_pct = 45.0;
    p.humidity_drift_pct_h = 0.2;
    const EnvironmentModel env(p);
    // After 4 h: 20 + 4·0.05 = 20.2 °C; 45 + 4·0.2 = 45.8 %.
    EXPECT_NEAR(env.temperature_c(4 * 3600.0), 20.2, 1e-12);
    EXPECT_NEAR(env.humidity_pct(4 * 3600.0), 45.8, 1e-12);
}

TEST(EnvironmentModel, SwingPeaksAQuarterPeriodIn) {
    EnvironmentParams p;
    p.temperature_drift_c_h = 0.0;
    p.temperature_swing_c = 0.1;
    p.temperature_swing_period_s = 4000.0;
    const EnvironmentModel env(p);
    EXPECT_NEAR(env.temperature_c(1000.0), 20.1, 1e-12);
    EXPECT_NEAR(env.temperature_c(3000.0), 19.9, 1e-12);
}

TEST(EnvironmentModel, ExcursionRampsHoldsAndReturns) {
    EnvironmentParams p;
    p.temperature_drift_c_h = 0.0;
    p.temperature_swing_c = 0.0;
    EnvironmentModel env(p);
    // +1.5 °C from t = 100 s, 60 s ramps, held 600 s: half-way up at 130 s, 21.5 °C from 160 s
    // to 760 s (outside clause 6.2's 20 ± 1 °C), back to 20 °C at 820 s.
    env.add_temperature_excursion({100.0, 1.5, 60.0, 600.0});
    EXPECT_NEAR(env.temperature_c(99.0), 20.0, 1e-12);
    EXPECT_NEAR(env.temperature_c(130.0), 20.75, 1e-12);
    EXPECT_NEAR(env.temperature_c(400.0), 21.5, 1e-12);
    EXPECT_NEAR(env.temperature_c(790.0), 20.75, 1e-12);
    EXPECT_NEAR(env.temperature_c(900.0), 20.0, 1e-12);
}

}  // namespace
}  // namespace gyrocal::sim
