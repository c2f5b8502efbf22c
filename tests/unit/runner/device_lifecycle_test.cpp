// The device lifecycle's policy (procedures/runner/device_lifecycle.hpp) on scripted devices:
// which errors are tried again and how often, what a failure reports, where it stops.

#include "gyrocal/runner/device_lifecycle.hpp"

#include <gtest/gtest.h>

#include <deque>

namespace gyrocal::runner {
namespace {

using drivers::DeviceState;

// A device whose connect and activate answer from a script (then succeed), counting calls.
class ScriptedDevice final : public drivers::Device {
  public:
    explicit ScriptedDevice(std::string name)
        : drivers::Device(drivers::DeviceKind::gyro, std::move(name)) {}
    std::deque<Result<void>> connect_script;
    std::deque<Result<void>> activate_script;
    int connects = 0;
    int activates = 0;
    int disconnects = 0;

  protected:
    Result<void> do_connect() override {
        ++connects;
        return next(connect_script);
    }
    Result<void> do_activate() override {
        ++activates;
        return next(activate_script);
    }
    void do_disconnect() override { ++disconnects; }

  private:
    static Result<void> next(std::deque<Result<void>>& script) {
        if (script.empty()) {
            return {};
        }
        auto r = script.front();
        script.pop_front();
        return r;
    }
};

std::vector<drivers::Device*> both(ScriptedDevice& a, ScriptedDevice& b) {
    return {&a, &b};
}

TEST(DeviceLifecycle, BringsEveryDeviceUpInOrderAndLetsThemGo) {
    ScriptedDevice table("turntable");
    ScriptedDevice gyro("gyro");
    EXPECT_FALSE(bring_up(both(table, gyro), LifecyclePolicy{}));
    EXPECT_EQ(table.state(), DeviceState::active);
    EXPECT_EQ(gyro.state(), DeviceState::active);
    let_go(both(table, gyro));
    EXPECT_EQ(table.state(), DeviceState::unconfigured);
    EXPECT_EQ(gyro.disconnects, 1);
}

TEST(DeviceLifecycle, AProbeStopsAtConnected) {
    ScriptedDevice table("turntable");
    LifecyclePolicy probe;
    probe.activate = false;
    EXPECT_FALSE(bring_up({&table}, probe));
    EXPECT_EQ(table.state(), DeviceState::connected);
    EXPECT_EQ(table.activates, 0);
}

TEST(DeviceLifecycle, ALinkErrorIsTriedAgainWithTheDelayBetweenTries) {
    ScriptedDevice gyro("gyro");
    gyro.connect_script = {make_error(Errc::timeout, "no reply"), make_error(Errc::io, "reset")};
    VirtualClock clock;
    LifecyclePolicy policy;
    policy.attempts = 3;
    policy.retry_delay = std::chrono::milliseconds(250);
    EXPECT_FALSE(bring_up({&gyro}, policy, &clock));
    EXPECT_EQ(gyro.connects, 3);  // two failures, then the answer
    // Two delays, none after the try that succeeded: 2 × 0.25 s.
    EXPECT_DOUBLE_EQ(seconds_between(Clock::time_point{}, clock.now()), 0.5);
    EXPECT_EQ(gyro.state(), DeviceState::active);
}

TEST(DeviceLifecycle, TheLastTriesErrorIsKeptWithTheDeviceTheStepAndTheCount) {
    ScriptedDevice table("turntable");
    ScriptedDevice gyro("gyro");
    gyro.connect_script = {make_error(Errc::io, "first"), make_error(Errc::io, "second"),
                           make_error(Errc::protocol, "bad CRC")};
    LifecyclePolicy policy;
    policy.attempts = 3;
    const auto failed = bring_up(both(table, gyro), policy);
    ASSERT_TRUE(failed);
    EXPECT_EQ(failed->device, "gyro");
    EXPECT_EQ(failed->step, "connect");
    EXPECT_EQ(failed->attempts, 3);
    EXPECT_EQ(failed->cause.code, Errc::protocol);
    EXPECT_EQ(failed->cause.message, "bad CRC");
    // The runner's form: the cause's code, the device and the step in front of its message.
    EXPECT_EQ(failed->error().code, Errc::protocol);
    EXPECT_EQ(failed->error().message, "gyro: connect: bad CRC");
    EXPECT_EQ(failed->error().describe(), "protocol: gyro: connect: bad CRC");
    EXPECT_EQ(table.state(), DeviceState::active);  // the one before it came up
}

TEST(DeviceLifecycle, AnErrorThatIsNotALinkErrorIsFinalAtOnce) {
    ScriptedDevice table("turntable");
    table.connect_script = {make_error(Errc::fault, "e-stop pressed")};
    LifecyclePolicy policy;
    policy.attempts = 5;
    const auto failed = bring_up({&table}, policy);
    ASSERT_TRUE(failed);
    EXPECT_EQ(table.connects, 1);
    EXPECT_EQ(failed->attempts, 1);
    EXPECT_EQ(failed->error().code, Errc::fault);
}

TEST(DeviceLifecycle, ItStopsAtTheFirstFailureAndNamesTheActivateStep) {
    ScriptedDevice table("turntable");
    ScriptedDevice gyro("gyro");
    table.activate_script = {make_error(Errc::invalid_argument, "drive refuses")};
    const auto failed = bring_up(both(table, gyro), LifecyclePolicy{});
    ASSERT_TRUE(failed);
    EXPECT_EQ(failed->device, "turntable");
    EXPECT_EQ(failed->step, "activate");
    EXPECT_EQ(failed->error().message, "turntable: activate: drive refuses");
    EXPECT_EQ(gyro.connects, 0);  // never reached
    EXPECT_EQ(table.state(), DeviceState::connected);
}

TEST(DeviceLifecycle, OneTryByDefault) {
    ScriptedDevice gyro("gyro");
    gyro.connect_script = {make_error(Errc::timeout, "no reply")};
    const auto failed = bring_up({&gyro}, LifecyclePolicy{});
    ASSERT_TRUE(failed);
    EXPECT_EQ(gyro.connects, 1);
    EXPECT_EQ(failed->attempts, 1);
}

TEST(DeviceLifecycle, ARestartReconnectsWhatIsNotActiveAndLeavesTheActiveAlone) {
    ScriptedDevice table("turntable");
    ScriptedDevice gyro("gyro");
    ASSERT_FALSE(bring_up(both(table, gyro), LifecyclePolicy{}));
    gyro.deactivate();  // as after a lost link: connected, not active
    LifecyclePolicy restart;
    restart.restart = true;
    EXPECT_FALSE(bring_up(both(table, gyro), restart));
    EXPECT_EQ(table.connects, 1);  // active: untouched
    EXPECT_EQ(table.disconnects, 0);
    EXPECT_EQ(gyro.disconnects, 1);  // disconnected first, then connected and activated again
    EXPECT_EQ(gyro.connects, 2);
    EXPECT_EQ(gyro.state(), DeviceState::active);
}

}  // namespace
}  // namespace gyrocal::runner
