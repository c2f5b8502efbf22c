// The in-process sim devices on their own SimStation: scheduled link losses
// (sim.faults.link_loss) and the run hook that restarts run-scoped physics.

#include "gyrocal/sim/devices/sim_devices.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "quiet_params.hpp"

namespace gyrocal::sim::devices {
namespace {

using namespace std::chrono_literals;
using drivers::Device;
using drivers::DeviceKind;
using drivers::DeviceState;
using ::testing::HasSubstr;

std::shared_ptr<SimStation> station_with_gyro_loss(VirtualClock& clock) {
    auto station = std::make_shared<SimStation>(gyrocal::sim::test::quiet_params(), clock);
    station->add_link_loss(LinkLossWindow{DeviceKind::gyro, 50.0, 10.0});
    return station;
}

TEST(SimDevicesLinkLoss, TheStationAnswersForItsWindowOnly) {
    VirtualClock clock;
    const auto station = station_with_gyro_loss(clock);
    EXPECT_FALSE(station->link_lost(DeviceKind::gyro, 49.999));
    EXPECT_TRUE(station->link_lost(DeviceKind::gyro, 50.0));  // [start, start + duration)
    EXPECT_TRUE(station->link_lost(DeviceKind::gyro, 59.999));
    EXPECT_FALSE(station->link_lost(DeviceKind::gyro, 60.0));
    EXPECT_FALSE(station->link_lost(DeviceKind::turntable, 55.0));
}

TEST(SimDevicesLinkLoss, GyroFailsDuringTheWindowAndRecoversAfterAReconnect) {
    VirtualClock clock;
    const auto station = station_with_gyro_loss(clock);
    SimGyroDaq gyro("gyro", station, Seconds{0.005});
    ASSERT_TRUE(gyro.connect().ok());
    ASSERT_TRUE(gyro.activate().ok());

    clock.advance_to(Clock::time_point{49s});
    ASSERT_TRUE(gyro.zero().ok());
    ASSERT_TRUE(gyro.software_trigger(1).ok());
    EXPECT_TRUE(gyro.read_latched(1, Seconds{0.1}).ok());

    clock.advance_to(Clock::time_point{55s});
    const auto lost = gyro.read_latched(2, Seconds{0.1});
    ASSERT_FALSE(lost.ok());
    EXPECT_EQ(lost.error().code, Errc::io);
    EXPECT_THAT(lost.error().message,
                HasSubstr("gyro: link lost (simulated, sim.faults.link_loss)"));
    EXPECT_EQ(gyro.state(), DeviceState::fault);
    // Reconnecting inside the window fails the same way.
    gyro.disconnect();
    const auto reconnect = gyro.connect();
    ASSERT_FALSE(reconnect.ok());
    EXPECT_EQ(reconnect.error().code, Errc::io);

    clock.advance_to(Clock::time_point{61s});
    gyro.disconnect();
    ASSERT_TRUE(gyro.connect().ok());
    ASSERT_TRUE(gyro.activate().ok());
    ASSERT_TRUE(gyro.zero().ok());
    ASSERT_TRUE(gyro.software_trigger(3).ok());
    const auto sample = gyro.read_latched(3, Seconds{0.1});
    ASSERT_TRUE(sample.ok());
    EXPECT_EQ(sample.value().trigger, 3U);
    EXPECT_GE(gyro.stats().errors, 2U);
}

// The sim gyro hands on the instrument's status as the typed status: warm-up (0x04) from 10 s
// for 5 s, a fault (0x80) from 20 s for 5 s, as sim.faults.gyro_status schedules them; before,
// between and after, neither. Latched samples carry no kind bit as a status.
TEST(SimDevicesGyroStatus, TheInstrumentsBitsBecomeTheTypedStatus) {
    VirtualClock clock;
    auto station = std::make_shared<SimStation>(gyrocal::sim::test::quiet_params(), clock);
    station->add_gyro_status(GyroStatusWindow{0x04, 10.0, 5.0, false});
    station->add_gyro_status(GyroStatusWindow{0x80, 20.0, 5.0, false});
    SimGyroDaq gyro("gyro", station, Seconds{0.005});
    ASSERT_TRUE(gyro.connect().ok());
    ASSERT_TRUE(gyro.activate().ok());
    ASSERT_TRUE(gyro.zero().ok());
    const auto status_at = [&](int t_s, std::uint32_t trigger) {
        clock.advance_to(Clock::time_point{std::chrono::seconds{t_s}});
        EXPECT_TRUE(gyro.software_trigger(trigger).ok());
        const auto s = gyro.read_latched(trigger, Seconds{0.1});
        EXPECT_TRUE(s.ok());
        return s ? s.value().status : drivers::GyroStatus{.fault = true, .warmup = true};
    };
    EXPECT_EQ(status_at(5, 1), (drivers::GyroStatus{.fault = false, .warmup = false}));
    EXPECT_EQ(status_at(12, 2), (drivers::GyroStatus{.fault = false, .warmup = true}));
    EXPECT_EQ(status_at(17, 3), (drivers::GyroStatus{.fault = false, .warmup = false}));
    EXPECT_EQ(status_at(22, 4), (drivers::GyroStatus{.fault = true, .warmup = false}));
    EXPECT_EQ(status_at(30, 5), (drivers::GyroStatus{.fault = false, .warmup = false}));
}

TEST(SimDevicesLinkLoss, EveryKindOfDeviceHonoursItsOwnWindow) {
    VirtualClock clock;
    auto station = std::make_shared<SimStation>(gyrocal::sim::test::quiet_params(), clock);
    station->add_link_loss(LinkLossWindow{DeviceKind::turntable, 10.0, 5.0});
    station->add_link_loss(LinkLossWindow{DeviceKind::trigger, 20.0, 5.0});
    station->add_link_loss(LinkLossWindow{DeviceKind::environment, 30.0, 5.0});
    SimTurntable table("table", station);
    SimTrigger trigger("trigger", station);
    SimEnvironment env("env", station);
    for (Device* d : std::initializer_list<Device*>{&table, &trigger, &env}) {
        ASSERT_TRUE(d->connect().ok());
        ASSERT_TRUE(d->activate().ok());
    }
    clock.advance_to(Clock::time_point{12s});
    EXPECT_EQ(table.status().error().code, Errc::io);
    EXPECT_TRUE(trigger.fire().ok());
    EXPECT_TRUE(env.read().ok());
    clock.advance_to(Clock::time_point{22s});
    EXPECT_EQ(trigger.fire().error().code, Errc::io);
    EXPECT_TRUE(env.read().ok());
    clock.advance_to(Clock::time_point{32s});
    EXPECT_EQ(env.read().error().code, Errc::io);
    clock.advance_to(Clock::time_point{40s});
    for (Device* d : std::initializer_list<Device*>{&table, &trigger, &env}) {
        EXPECT_EQ(d->state(), DeviceState::fault) << d->name();
        ASSERT_TRUE(d->connect().ok()) << d->name();  // from fault, connect() re-opens
        ASSERT_TRUE(d->activate().ok()) << d->name();
    }
    EXPECT_TRUE(table.status().ok());
    EXPECT_TRUE(trigger.fire().ok());
    EXPECT_TRUE(env.read().ok());
}

TEST(SimDevicesRun, TheTurntablesBeginRunRestartsARunScopedStation) {
    VirtualClock clock;
    auto params = gyrocal::sim::test::quiet_params();
    params.run_scoped = true;
    auto station = std::make_shared<SimStation>(params, clock);
    SimTurntable table("table", station);
    SimGyroDaq gyro("gyro", station, Seconds{0.005});
    ASSERT_TRUE(table.connect().ok() && table.activate().ok());
    ASSERT_TRUE(gyro.connect().ok() && gyro.activate().ok());
    ASSERT_TRUE(table.move_to(Angle::degrees(200.0), AngularRate::deg_per_s(100.0)).ok());
    clock.sleep_for(10s);
    ASSERT_NEAR(station->truth().table_true_deg, 200.0, 1e-9);

    ASSERT_TRUE(gyro.begin_run("7.4/rate=60/repeat=2").ok());
    ASSERT_TRUE(table.begin_run("7.4/rate=60/repeat=2").ok());
    EXPECT_EQ(station->truth().table_true_deg, 0.0);
    const auto p = table.position();
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p.value().angle.deg(), 0.0);
}

TEST(SimDevicesRun, BeginRunChangesNothingWithoutRunScope) {
    VirtualClock clock;
    auto station = std::make_shared<SimStation>(gyrocal::sim::test::quiet_params(), clock);
    SimTurntable table("table", station);
    ASSERT_TRUE(table.connect().ok() && table.activate().ok());
    ASSERT_TRUE(table.move_to(Angle::degrees(200.0), AngularRate::deg_per_s(100.0)).ok());
    clock.sleep_for(10s);
    ASSERT_TRUE(table.begin_run("7.4/rate=60/repeat=2").ok());
    EXPECT_NEAR(station->truth().table_true_deg, 200.0, 1e-9);
}

}  // namespace
}  // namespace gyrocal::sim::devices
