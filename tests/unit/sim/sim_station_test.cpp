// The station facade: physics evaluated at clock.now(), streams, triggers, determinism.

#include "gyrocal/sim/sim_station.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "quiet_params.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;

TEST(SimStation, PhysicsFollowsTheVirtualClock) {
    VirtualClock clock;
    SimStation station(test::quiet_params(), clock);
    ASSERT_TRUE(station.move_to(90.0, 60.0).ok());
    EXPECT_TRUE(station.table().status.moving);
    // 90° at 60 °/s, a = 120 °/s²: 0.5 + (90 − 30)/60 + 0.5 = 2 s.
    clock.sleep_for(2s);
    const TableSnapshot s = station.table();
    EXPECT_FALSE(s.status.moving);
    EXPECT_TRUE(s.status.in_position);
    EXPECT_NEAR(s.position_deg, 90.0, 1e-12);
    EXPECT_NEAR(station.truth().sensed_deg, 90.0, 1e-12);
}

TEST(SimStation, StreamsSamplesOnItsGridWithSequenceNumbers) {
    VirtualClock clock;
    SimStation station(test::quiet_params(), clock);
    const int port = station.open_daq_port();
    station.daq_stream(port, 200.0);
    clock.sleep_for(1s);
    const auto samples = station.daq_drain(port);
    // Ticks at n/200 s for n = 1 … 200 inside (0, 1 s].
    ASSERT_EQ(samples.size(), 200U);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        EXPECT_EQ(samples[i].sequence, i);
        EXPECT_NEAR(samples[i].reading.t, static_cast<double>(i + 1) / 200.0, 1e-12);
        EXPECT_FALSE(samples[i].latched);
    }
    station.daq_stream(port, 0.0);
    clock.sleep_for(1s);
    EXPECT_TRUE(station.daq_drain(port).empty());
}

TEST(SimStation, TriggerLatchesTableAndGyroAtTheSameInstant) {
    VirtualClock clock;
    SimStation station(test::quiet_params(), clock);
    const int port = station.open_daq_port();
    ASSERT_TRUE(station.move_to(360.0, 60.0).ok());
    clock.sleep_for(3s);  // mid-cruise: 15° + 60·2.5 = 165°
    station.trigger(17);
    const auto latch = station.table_latch();
    ASSERT_TRUE(latch.has_value());
    EXPECT_EQ(latch->trigger_id, 17U);
    EXPECT_NEAR(latch->position_deg, 165.0, 1e-9);
    const auto samples = station.daq_drain(port);
    ASSERT_EQ(samples.size(), 1U);
    EXPECT_TRUE(samples[0].latched);
    EXPECT_EQ(samples[0].trigger_id, 17U);
    EXPECT_DOUBLE_EQ(samples[0].reading.t, latch->t);
    EXPECT_NEAR(samples[0].reading.sensed_deg, 165.0, 1e-9);
}

TEST(SimStation, SameSeedAndRequestsGiveTheSameReadings) {
    // Default parameters: every error and noise source on.
    const auto run = [](std::uint64_t seed) {
        VirtualClock clock;
        SimParams p;
        p.seed = seed;
        SimStation station(p, clock);
        const int port = station.open_daq_port();
        std::vector<double> angles;
        for (double target : {30.0, 120.0, 360.0}) {
            (void)station.move_to(0.0, 300.0);
            clock.sleep_for(3s);
            (void)station.zero_table();
            station.daq_zero();
            (void)station.move_to(target, 60.0);
            clock.sleep_for(10s);
            station.trigger(1);
            angles.push_back(station.daq_drain(port).back().reading.angle_deg);
            angles.push_back(station.table_latch()->position_deg);
        }
        return angles;
    };
    EXPECT_EQ(run(11), run(11));  // bit for bit
    EXPECT_NE(run(11), run(12));
}

TEST(SimStation, EnvironmentAndExcursions) {
    VirtualClock clock;
    SimParams p = test::quiet_params();
    p.environment.temperature_drift_c_h = 0.0;
    p.environment.temperature_swing_c = 0.0;
    SimStation station(p, clock);
    EXPECT_NEAR(station.environment().temperature_c, 20.0, 1e-12);
    station.add_temperature_excursion(1.5, 10.0, 100.0);
    clock.sleep_for(50s);
    EXPECT_NEAR(station.environment().temperature_c, 21.5, 1e-12);
}

TEST(SimStation, HourOfDwellCostsNoWallTime) {
    VirtualClock clock;
    SimStation station(SimParams{}, clock);
    const auto wall0 = std::chrono::steady_clock::now();
    clock.sleep_for(1h);
    (void)station.truth();
    // 360 000 noise steps; a minute is an absurdly generous bound on any machine.
    EXPECT_LT(std::chrono::steady_clock::now() - wall0, 60s);
    EXPECT_NEAR(station.truth().t, 3600.0, 1e-9);
}

}  // namespace
}  // namespace gyrocal::sim
