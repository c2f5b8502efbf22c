// serial-turntable against the simulator's LineTurntableServer on a pty, both on one
// VirtualClock: every figure is the sim's closed-form truth, worked out in the comments.
// Quiet params: no positioning or rate error, so the encoder reads the target exactly;
// max rate 300 °/s, acceleration 120 °/s².

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "gyrocal/drivers/serial/line_turntable.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "line_variants.hpp"
#include "quiet_params.hpp"

namespace gyrocal::drivers::serial {
namespace {

using namespace std::chrono_literals;

TurntableParams table_params(const std::string& device) {
    TurntableParams p;
    p.link.device = device;
    p.link.timeout_ms = 200;
    p.link.retries = 2;
    p.link.poll_interval_ms = 10;
    return p;
}

class SerialTurntable : public ::testing::TestWithParam<LineDriver> {
  protected:
    void SetUp() override {
        server_.start();
        ASSERT_TRUE(table_->connect().ok());
        ASSERT_TRUE(table_->activate().ok());
    }
    void TearDown() override {
        table_->disconnect();
        server_.stop();
    }
    double position_deg() {
        auto p = table_->position();
        EXPECT_TRUE(p.ok()) << (p.ok() ? "" : p.error().describe());
        return p.ok() ? p.value().angle.deg() : -999.0;
    }

    VirtualClock clock_;
    sim::SimStation station_{sim::test::quiet_params(), clock_};
    sim::LinkFaults faults_;
    sim::LineTurntableServer server_{station_, faults_};
    std::unique_ptr<Turntable> table_ =
        make_line_table(GetParam(), table_params(server_.endpoint()), clock_);
};

TEST_P(SerialTurntable, MovesAndReportsPositionAndStatusAsTheSim) {
    ASSERT_TRUE(table_->move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)).ok());
    // Trapezoid: 0.5 s ramp to 60 °/s covers 15°, cruise 60° takes 1 s, 0.5 s ramp down 15°.
    // At t = 1 s: 15° + 60·0.5 = 45°, moving.
    clock_.sleep_for(1s);
    EXPECT_NEAR(position_deg(), 45.0, 1e-9);
    auto moving = table_->status();
    ASSERT_TRUE(moving.ok());
    EXPECT_TRUE(moving.value().moving);
    EXPECT_FALSE(moving.value().in_position);
    // At t = 2 s it stands at 90°, as the sim's own snapshot and truth say.
    clock_.sleep_for(1s);
    EXPECT_NEAR(position_deg(), 90.0, 1e-9);
    EXPECT_NEAR(station_.table().position_deg, 90.0, 1e-9);
    EXPECT_NEAR(station_.truth().table_true_deg, 90.0, 1e-9);
    auto s = table_->status();
    ASSERT_TRUE(s.ok());
    EXPECT_TRUE(s.value().ready);
    EXPECT_TRUE(s.value().in_position);
    EXPECT_TRUE(s.value().remote);
    EXPECT_FALSE(s.value().moving);
    EXPECT_FALSE(s.value().fault);
    EXPECT_EQ(s.value().fault_code, 0);
    const DeviceStats st = table_->stats();
    // IDN? at connect, then POS?, STA?, POS?, STA? and the MOV: 6 requests, none failed.
    EXPECT_EQ(st.requests, 6U);
    EXPECT_EQ(st.errors, 0U);
    EXPECT_GT(st.max_latency_ms, 0.0);
}

TEST_P(SerialTurntable, ZeroThenRelativeMove) {
    ASSERT_TRUE(table_->move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0)).ok());
    clock_.sleep_for(2s);  // 30°: a 0.5 s up, 0.5 s down triangle, done in 1 s
    ASSERT_TRUE(table_->zero().ok());
    EXPECT_NEAR(position_deg(), 0.0, 1e-9);
    EXPECT_NEAR(station_.table().position_deg, 0.0, 1e-9);
    // 10° at 10 °/s: ramps of 1/12 s (0.41667° each) and 9.1667° of cruise, 1.0833 s in all.
    ASSERT_TRUE(table_->move_by(Angle::degrees(10.0), AngularRate::deg_per_s(10.0)).ok());
    clock_.sleep_for(2s);
    EXPECT_NEAR(position_deg(), 10.0, 1e-9);
    // The table turned 30° + 10° in truth.
    EXPECT_NEAR(station_.truth().table_true_deg, 40.0, 1e-9);
}

TEST_P(SerialTurntable, SpinThenStop) {
    ASSERT_TRUE(table_->spin(AngularRate::deg_per_s(10.0)).ok());
    // Ramp 1/12 s covers 10²/(2·120) = 0.416667°; 11/12 s of cruise adds 9.166667°: 9.583333°.
    clock_.sleep_for(1s);
    EXPECT_NEAR(position_deg(), 9.5833333, 1e-6);
    ASSERT_TRUE(table_->stop().ok());
    // The ramp down mirrors the ramp up (+0.416667°): 10° exactly, at rest.
    clock_.sleep_for(1s);
    EXPECT_NEAR(position_deg(), 10.0, 1e-6);
}

TEST_P(SerialTurntable, PointsItsAxis) {
    ASSERT_NE(table_->axis_pointer(), nullptr);
    ASSERT_TRUE(table_->axis_pointer()->set_pointing(Pointing::north).ok());
    clock_.sleep_for(21s);  // pointing_time_s = 20 s
    auto p = table_->pointing();
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p.value(), Pointing::north);
    EXPECT_EQ(station_.table().pointing, Pointing::north);
}

TEST_P(SerialTurntable, TriggerLatchesThePosition) {
    ASSERT_TRUE(table_->move_to(Angle::degrees(360.0), AngularRate::deg_per_s(60.0)).ok());
    clock_.sleep_for(3s);  // 15° of ramp + 60 °/s · 2.5 s = 165°
    ASSERT_TRUE(table_->position_latch()->request_latch(42).ok());
    ASSERT_NE(table_->position_latch(), nullptr);
    auto latched = table_->position_latch()->latched_position(42);
    ASSERT_TRUE(latched.ok()) << latched.error().describe();
    EXPECT_NEAR(latched.value().angle.deg(), 165.0, 1e-9);
    ASSERT_TRUE(latched.value().trigger.has_value());
    EXPECT_EQ(*latched.value().trigger, 42U);
    // Another id never comes: a timeout after timeout_ms (200 ms) of station time.
    const auto t0 = clock_.now();
    auto other = table_->position_latch()->latched_position(43);
    ASSERT_FALSE(other.ok());
    EXPECT_EQ(other.error().code, Errc::timeout);
    EXPECT_GE(clock_.now() - t0, 200ms);
    EXPECT_LT(clock_.now() - t0, 220ms);  // one poll interval (10 ms) of slack
}

TEST_P(SerialTurntable, GarbageLinesAreSkippedAndCounted) {
    faults_.garbage_replies = 3;
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(position_deg(), 0.0, 1e-9);
    }
    const DeviceStats st = table_->stats();
    // One noise line before each of the three replies, none needing a retry.
    EXPECT_EQ(st.garbage, 3U);
    EXPECT_EQ(st.bad_checksums, 0U);
    EXPECT_EQ(st.retries, 0U);
    EXPECT_EQ(st.errors, 0U);
}

TEST_P(SerialTurntable, BadChecksumsAreCountedAndRetried) {
    faults_.corrupt_replies = 2;
    // Two damaged replies, then the third attempt (retries = 2) gets a good one.
    EXPECT_NEAR(position_deg(), 0.0, 1e-9);
    DeviceStats st = table_->stats();
    EXPECT_EQ(st.bad_checksums, 2U);
    EXPECT_EQ(st.retries, 2U);
    EXPECT_EQ(st.errors, 0U);
    // Three damaged replies exhaust the attempts: a protocol error, the link still up.
    faults_.corrupt_replies = 3;
    auto p = table_->position();
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, Errc::protocol);
    EXPECT_EQ(table_->state(), DeviceState::active);
    st = table_->stats();
    EXPECT_EQ(st.bad_checksums, 5U);
    EXPECT_EQ(st.retries, 4U);
    EXPECT_EQ(st.errors, 1U);
}

TEST_P(SerialTurntable, ARelativeMoveIsNeverSentTwice) {
    faults_.corrupt_command_replies = 1;  // the MVR's reply, not its TGT?'s
    auto r = table_->move_by(Angle::degrees(10.0), AngularRate::deg_per_s(10.0));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    EXPECT_NE(r.error().message.find("not retried"), std::string::npos) << r.error().message;
    clock_.sleep_for(3s);
    // The controller did act on it, once: 10°, not 20°.
    EXPECT_EQ(station_.truth().moves, 1U);
    EXPECT_NEAR(position_deg(), 10.0, 1e-9);
}

TEST_P(SerialTurntable, ASilentControllerTimesOutAfterEveryAttempt) {
    faults_.silent = true;
    auto p = table_->position();
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, Errc::timeout);
    DeviceStats st = table_->stats();
    EXPECT_EQ(st.timeouts, 3U);  // 1 + retries (2)
    EXPECT_EQ(st.retries, 2U);
    // One reply lost, the next attempt answers.
    faults_.silent = false;
    faults_.drop_replies = 1;
    EXPECT_NEAR(position_deg(), 0.0, 1e-9);
    st = table_->stats();
    EXPECT_EQ(st.timeouts, 4U);
    EXPECT_EQ(st.retries, 3U);
}

class SerialTurntableHangUp : public ::testing::TestWithParam<LineDriver> {};

TEST_P(SerialTurntableHangUp, ADeviceThatDoesNotComeBackIsLost) {
    VirtualClock clock_;
    sim::SimStation station_(sim::test::quiet_params(), clock_);
    sim::LinkFaults faults_;
    sim::LineTurntableServer server_{station_, faults_};
    server_.start();
    TurntableParams params = table_params(server_.endpoint());
    params.link.reconnect_ms = 0;  // one try: the pty is gone for good
    auto table_ = make_line_table(GetParam(), params, clock_);
    ASSERT_TRUE(table_->connect().ok());
    ASSERT_TRUE(table_->activate().ok());
    faults_.close_next = 1;
    auto p = table_->position();
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, Errc::io);
    EXPECT_NE(p.error().message.find("end of file"), std::string::npos) << p.error().message;
    EXPECT_NE(p.error().message.find("and did not come back"), std::string::npos)
        << p.error().message;
    EXPECT_EQ(table_->state(), DeviceState::fault);
    EXPECT_EQ(table_->stats().errors, 1U);
    // Nothing more is sent to a faulted device.
    auto again = table_->move_to(Angle::degrees(1.0), AngularRate::deg_per_s(1.0));
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.error().code, Errc::invalid_state);
    server_.stop();
}

// A USB adapter unplugged and plugged back in: the device disappears and reappears at the same
// path (here a symlink, as /dev/serial/by-id/… is, re-pointed at a new pty). The driver reopens
// it and the request is answered: nothing faults (issue 16.4).
TEST_P(SerialTurntableHangUp, ADeviceThatReappearsAtItsPathIsReopened) {
    VirtualClock clock;
    sim::SimStation station(sim::test::quiet_params(), clock);
    sim::LinkFaults first_faults;
    sim::LinkFaults second_faults;
    auto first = std::make_unique<sim::LineTurntableServer>(station, first_faults);
    first->start();
    const auto dir =
        std::filesystem::temp_directory_path() / ("gyrocal-hangup-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto link = dir / "ttyUSB0";
    std::filesystem::remove(link);
    std::filesystem::create_symlink(first->endpoint(), link);
    auto table = make_line_table(GetParam(), table_params(link.string()), clock);
    ASSERT_TRUE(table->connect().ok());
    ASSERT_TRUE(table->activate().ok());
    ASSERT_TRUE(table->move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0)).ok());
    clock.sleep_for(2s);

    // The adapter goes at the next request and is back 300 ms later at the same path. Its
    // link goes with it, as udev's does: left pointing at the dead /dev/pts/N, the driver's
    // reopen could reach the pty the kernel hands that index to next (another test's).
    first_faults.close_next = 1;
    std::filesystem::remove(link);
    sim::LineTurntableServer second(station, second_faults);
    std::thread replug([&] {
        std::this_thread::sleep_for(300ms);
        second.start();
        const auto tmp = dir / "ttyUSB0.new";
        std::filesystem::remove(tmp);
        std::filesystem::create_symlink(second.endpoint(), tmp);
        std::filesystem::rename(tmp, link);  // atomic, as udev re-creating the link
    });
    auto p = table->position();
    replug.join();
    ASSERT_TRUE(p.ok()) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 30.0, 1e-9);  // the controller kept its state
    EXPECT_EQ(table->state(), DeviceState::active);
    EXPECT_EQ(table->stats().reconnects, 1U);
    ASSERT_TRUE(table->move_by(Angle::degrees(10.0), AngularRate::deg_per_s(60.0)).ok());
    clock.sleep_for(2s);
    auto q = table->position();
    ASSERT_TRUE(q.ok()) << q.error().describe();
    EXPECT_NEAR(q.value().angle.deg(), 40.0, 1e-9);
    table->disconnect();
    first->stop();
    second.stop();
    std::filesystem::remove_all(dir);
}

TEST_P(SerialTurntable, EstopIsAFaultAndNoMotionUntilCleared) {
    ASSERT_TRUE(table_->move_to(Angle::degrees(360.0), AngularRate::deg_per_s(60.0)).ok());
    clock_.sleep_for(1s);
    ASSERT_TRUE(table_->emergency_stop().ok());
    clock_.sleep_for(2s);  // e-stop braking at 1200 °/s² from 60 °/s takes 0.05 s
    auto s = table_->status();
    ASSERT_TRUE(s.ok());
    EXPECT_TRUE(s.value().fault);
    EXPECT_TRUE(s.value().estop);
    EXPECT_FALSE(s.value().moving);
    EXPECT_EQ(s.value().fault_code, 2);  // 2: e-stop
    // A POS? reply with the e-stop bit is a device fault, not a position (issue 16.3).
    const auto during = table_->position();
    ASSERT_FALSE(during.ok());
    EXPECT_EQ(during.error().code, Errc::fault);
    EXPECT_NE(during.error().message.find("e-stop"), std::string::npos);
    const double stopped = station_.table().position_deg;
    // At 45° and 60 °/s after 1 s; braking adds 60²/(2·1200) = 1.5°: 46.5°.
    EXPECT_NEAR(stopped, 46.5, 1e-6);
    const std::uint64_t moves = station_.truth().moves;

    auto refused = table_->move_to(Angle::degrees(10.0), AngularRate::deg_per_s(10.0));
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().code, Errc::fault);  // ERR 2
    auto refused_spin = table_->spin(AngularRate::deg_per_s(5.0));
    ASSERT_FALSE(refused_spin.ok());
    EXPECT_EQ(refused_spin.error().code, Errc::fault);
    clock_.sleep_for(1s);
    EXPECT_NEAR(station_.table().position_deg, stopped, 1e-9);
    EXPECT_EQ(station_.truth().moves, moves);
    EXPECT_EQ(table_->state(), DeviceState::active);  // the link is fine, the table is not

    ASSERT_TRUE(table_->clear_fault().ok());
    s = table_->status();
    ASSERT_TRUE(s.ok());
    EXPECT_FALSE(s.value().fault);
    EXPECT_FALSE(s.value().estop);
    ASSERT_TRUE(table_->move_by(Angle::degrees(10.0), AngularRate::deg_per_s(10.0)).ok());
    clock_.sleep_for(2s);
    EXPECT_NEAR(position_deg(), stopped + 10.0, 1e-9);
}

class SerialTurntableRefusals : public ::testing::TestWithParam<LineDriver> {};

TEST_P(SerialTurntableRefusals, ErrRepliesMapToErrc) {
    VirtualClock clock;
    sim::SimStation station{sim::test::quiet_params(), clock};
    sim::LinkFaults faults;
    sim::LineTurntableServer server{station, faults};
    server.start();
    // A driver configured for a faster table than the sim's 300 °/s, so the controller itself
    // refuses: "ERR 5 rate 400 deg/s outside (0, 300]" → invalid_argument (docs/protocols.md: 5 bad
    // request).
    TurntableParams p = table_params(server.endpoint());
    p.max_rate_deg_s = 1000.0;
    auto table = make_line_table(GetParam(), p, clock);
    ASSERT_TRUE(table->connect().ok());
    ASSERT_TRUE(table->activate().ok());
    auto r = table->move_to(Angle::degrees(90.0), AngularRate::deg_per_s(400.0));
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::invalid_argument);
    EXPECT_NE(r.error().message.find("ERR 5"), std::string::npos) << r.error().message;
    // Under the local panel the controller answers ERR 1 → invalid_state; the driver need not
    // read the remote bit first. A stop is still taken.
    station.set_remote(false);
    auto local = table->move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0));
    ASSERT_FALSE(local.ok());
    EXPECT_EQ(local.error().code, Errc::invalid_state);
    EXPECT_NE(local.error().message.find("ERR 1"), std::string::npos) << local.error().message;
    EXPECT_TRUE(table->stop().ok());
    auto st = table->status();
    ASSERT_TRUE(st.ok());
    EXPECT_FALSE(st.value().remote);
    EXPECT_FALSE(st.value().ready);
    station.set_remote(true);
    // A latch before any trigger: ERR 1 "no position latched yet", polled until the timeout.
    auto latch = table->position_latch()->latched_position(5);
    ASSERT_FALSE(latch.ok());
    EXPECT_EQ(latch.error().code, Errc::timeout);
    table->disconnect();
    server.stop();
}

class SerialTurntableConnect : public ::testing::TestWithParam<LineDriver> {};

TEST_P(SerialTurntableConnect, AMissingDeviceIsAnIoError) {
    VirtualClock clock;
    auto table = make_line_table(GetParam(), table_params("/dev/gyrocal-no-such-tty"), clock);
    auto r = table->connect();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_NE(r.error().message.find("/dev/gyrocal-no-such-tty"), std::string::npos);
    EXPECT_EQ(table->state(), DeviceState::unconfigured);
}

INSTANTIATE_TEST_SUITE_P(Lines, SerialTurntable,
                         ::testing::Values(LineDriver::native, LineDriver::stream),
                         line_driver_name);
INSTANTIATE_TEST_SUITE_P(Lines, SerialTurntableHangUp,
                         ::testing::Values(LineDriver::native, LineDriver::stream),
                         line_driver_name);
INSTANTIATE_TEST_SUITE_P(Lines, SerialTurntableRefusals,
                         ::testing::Values(LineDriver::native, LineDriver::stream),
                         line_driver_name);
INSTANTIATE_TEST_SUITE_P(Lines, SerialTurntableConnect,
                         ::testing::Values(LineDriver::native, LineDriver::stream),
                         line_driver_name);

}  // namespace
}  // namespace gyrocal::drivers::serial
