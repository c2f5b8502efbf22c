// host-trigger: fires its attached targets in software, on the station clock; reaches the CAN
// gyro driver (a TriggerTarget) over the socketpair carrier of the simulator.

#include "gyrocal/api/host_trigger.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/drivers/can/socketcan_gyro.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "quiet_params.hpp"
#include "raw_io.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

struct RecordingTarget final : TriggerTarget {
    explicit RecordingTarget(Clock& c, bool fails = false) : clock(c), fail(fails) {}
    Result<void> on_trigger(std::uint32_t id) override {
        seen.push_back({id, clock.now()});
        if (fail) {
            return make_error(Errc::io, "target down");
        }
        return {};
    }
    Clock& clock;
    bool fail;
    std::vector<TriggerEvent> seen;
};

TEST(HostTrigger, FiresReachTheTargetWithIncreasingIdsAndClockTimes) {
    VirtualClock clock;
    HostTrigger trigger("trigger", clock);
    RecordingTarget target(clock);
    trigger.attach(target);
    ASSERT_TRUE(trigger.connect().ok());
    ASSERT_TRUE(trigger.activate().ok());
    const auto t0 = clock.now();
    const auto a = trigger.fire();
    clock.sleep_for(1s);
    const auto b = trigger.fire();
    ASSERT_TRUE(a.ok() && b.ok());
    // Ids 1 then 2; the second one second later on the station clock.
    EXPECT_EQ(a.value().id, 1U);
    EXPECT_EQ(b.value().id, 2U);
    EXPECT_EQ(a.value().t, t0);
    EXPECT_DOUBLE_EQ(seconds_between(a.value().t, b.value().t), 1.0);
    ASSERT_EQ(target.seen.size(), 2U);
    EXPECT_EQ(target.seen[0].id, 1U);
    EXPECT_EQ(target.seen[1].id, 2U);
    EXPECT_EQ(target.seen[1].t, b.value().t);
}

TEST(HostTrigger, ATrainOfFiveAtHalfASecondIsTwoSecondsOfStationTime) {
    VirtualClock clock;
    HostTrigger trigger("trigger", clock);
    RecordingTarget target(clock);
    trigger.attach(target);
    ASSERT_TRUE(trigger.connect().ok());
    ASSERT_TRUE(trigger.activate().ok());
    const auto t0 = clock.now();
    const auto train = trigger.fire_train(5, 0.5s);
    ASSERT_TRUE(train.ok());
    ASSERT_EQ(train.value().size(), 5U);
    // Fires at 0, 0.5, 1.0, 1.5, 2.0 s: four periods, and no wait after the last.
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(train.value()[i].id, i + 1);
        EXPECT_DOUBLE_EQ(seconds_between(t0, train.value()[i].t), 0.5 * static_cast<double>(i));
    }
    EXPECT_DOUBLE_EQ(seconds_between(t0, clock.now()), 2.0);
    EXPECT_EQ(target.seen.size(), 5U);
}

TEST(HostTrigger, AFailingTargetDoesNotStopTheOthers) {
    VirtualClock clock;
    HostTrigger trigger("trigger", clock);
    RecordingTarget bad(clock, true);
    RecordingTarget good(clock);
    trigger.attach(bad);
    trigger.attach(good);
    ASSERT_TRUE(trigger.connect().ok());
    ASSERT_TRUE(trigger.activate().ok());
    const auto r = trigger.fire();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_EQ(good.seen.size(), 1U);
    EXPECT_EQ(trigger.stats().errors, 1U);
    EXPECT_EQ(trigger.stats().requests, 2U);
}

TEST(HostTrigger, NeedsAnActiveDevice) {
    VirtualClock clock;
    HostTrigger trigger("trigger", clock);
    EXPECT_EQ(trigger.fire().error().code, Errc::invalid_state);
}

TEST(HostTrigger, ReachesTheCanGyroDriver) {
    VirtualClock clock;
    sim::SimStation station(sim::test::quiet_params(), clock);
    sim::LinkFaults faults;
    int fd = -1;
    auto server = sim::CanGyroServer::socketpair(station, faults, {}, &fd);
    gyrocal::test::RawFd bus(fd);
    server->start();
    SocketCanGyro gyro("gyro", clock, CanGyroOptions{}, socketpair_carrier_factory(bus.get()));
    ASSERT_TRUE(gyro.connect().ok());
    ASSERT_TRUE(gyro.activate().ok());
    ASSERT_TRUE(gyro.zero().ok());
    // What wire_triggers attaches for a DAQ a host timer does not reach.
    struct DaqTarget final : TriggerTarget {
        GyroDaq& daq;
        explicit DaqTarget(GyroDaq& d) : daq(d) {}
        Result<void> on_trigger(std::uint32_t id) override { return daq.software_trigger(id); }
    } target(gyro);
    HostTrigger trigger("trigger", clock);
    trigger.attach(target);
    ASSERT_TRUE(trigger.connect().ok());
    ASSERT_TRUE(trigger.activate().ok());
    ASSERT_TRUE(station.move_to(30.0, 60.0).ok());
    clock.sleep_for(2s);
    const auto e = trigger.fire();
    ASSERT_TRUE(e.ok());
    const auto s = gyro.read_latched(e.value().id, 1s);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    EXPECT_EQ(*s.value().trigger, 1U);
    EXPECT_EQ(s.value().counts, 83040);  // 30° · 2768 counts/°
    EXPECT_EQ(station.table_latch()->trigger_id, 1U);
    gyro.disconnect();
    server->stop();
}

TEST(HostTriggerPlugin, LoadsAndRejectsParameters) {
    PluginRegistry registry;
    ASSERT_TRUE(
        registry.load(std::filesystem::path{GYROCAL_PLUGIN_BUILD_DIR} / "gyrocal-trigger.so").ok());
    const FactoryInfo* info = registry.find("host-trigger");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->kind, DeviceKind::trigger);
    VirtualClock clock;
    HostContext host;
    host.clock = &clock;
    host.config_dir = ".";
    DiagnosticSink ok_sink;
    FactoryArgs ok{"trigger", parse_yaml("type: host-trigger\n", "s.yaml"), "s.yaml", &host};
    auto device =
        registry.create("host-trigger", DeviceKind::trigger, ok, {"s.yaml", 1, 1}, ok_sink);
    ASSERT_NE(device, nullptr);
    auto* trigger = dynamic_cast<TriggerTimer*>(device.get());
    ASSERT_NE(trigger, nullptr);
    ASSERT_TRUE(trigger->connect().ok());
    ASSERT_TRUE(trigger->activate().ok());
    EXPECT_EQ(trigger->fire().value().id, 1U);

    DiagnosticSink sink;
    FactoryArgs bad{"trigger", parse_yaml("type: host-trigger\nperiod: 1\n", "s.yaml"), "s.yaml",
                    &host};
    EXPECT_EQ(registry.create("host-trigger", DeviceKind::trigger, bad, {"s.yaml", 1, 1}, sink),
              nullptr);
    try {
        sink.throw_if_any();
        FAIL() << "expected a diagnostic";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 1U);
        // "period" is at line 2, column 1.
        EXPECT_EQ(e.diagnostics()[0].where.line, 2);
        EXPECT_EQ(e.diagnostics()[0].where.column, 1);
        EXPECT_EQ(e.diagnostics()[0].field, "trigger.driver.period");
    }
}

}  // namespace
}  // namespace gyrocal::drivers
