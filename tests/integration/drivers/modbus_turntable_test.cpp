// modbus-turntable against the simulator's turntable controller over Modbus TCP (loopback)
// and RTU (a pty): motion, zero, status, pointing and latches checked against the sim's true
// state, and each link fault met with its counter.

#include "gyrocal/drivers/modbus/modbus_turntable.hpp"

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <array>
#include <atomic>
#include <chrono>
#include <fstream>
#include <string>
#include <thread>

#include "modbus_test_support.hpp"

namespace gyrocal::drivers::modbus {
namespace {

using namespace std::chrono_literals;

// The statistics gained from `before` to `now`.
DeviceStats delta(const DeviceStats& before, DeviceStats now) {
    now.requests -= before.requests;
    now.errors -= before.errors;
    now.timeouts -= before.timeouts;
    now.retries -= before.retries;
    now.reconnects -= before.reconnects;
    return now;
}

class ModbusTurntableTest : public ::testing::TestWithParam<bool> {
  protected:
    void SetUp() override {
        ASSERT_TRUE(sim_.table->connect()) << "connect";
        ASSERT_TRUE(sim_.table->activate());
    }
    ModbusTurntable& table() { return *sim_.table; }
    // The statistics gained since `before`.
    DeviceStats since(const DeviceStats& before) const {
        return delta(before, sim_.table->stats());
    }

    test::SimTable sim_{GetParam()};
};

TEST_P(ModbusTurntableTest, ConnectReadsTheAckAndTheLimits) {
    // One read, 16–34: command_ack, max_rate_deg_s, accel_deg_s2; the sim's 300 °/s and
    // 120 °/s² are exact in float32.
    const DeviceStats s = table().stats();
    EXPECT_EQ(s.requests, 1U);
    EXPECT_EQ(s.errors, 0U);
    EXPECT_EQ(table().limits().max_rate.deg_s(), 300.0);
    EXPECT_EQ(table().limits().accel_deg_s2, 120.0);
}

TEST_P(ModbusTurntableTest, IdleStatus) {
    auto s = table().status();
    ASSERT_TRUE(s) << s.error().describe();
    // Register 37 = ready (1) + in position (4) + remote (32).
    EXPECT_TRUE(s.value().ready);
    EXPECT_TRUE(s.value().in_position);
    EXPECT_TRUE(s.value().remote);
    EXPECT_FALSE(s.value().moving);
    EXPECT_FALSE(s.value().fault);
    EXPECT_FALSE(s.value().estop);
    EXPECT_FALSE(s.value().pointing_busy);
    EXPECT_EQ(s.value().fault_code, 0);
}

TEST_P(ModbusTurntableTest, MoveToReachesTheTarget) {
    ASSERT_TRUE(table().move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    EXPECT_EQ(sim_.station.truth().moves, 1U);
    auto moving = table().status();
    ASSERT_TRUE(moving);
    EXPECT_TRUE(moving.value().moving);
    // 90° at 60 °/s with 120 °/s²: accelerate 0.5 s (15°), cruise 1 s (60°), brake 0.5 s
    // (15°): at rest on 90° after 2 s.
    sim_.clock.sleep_for(2s);
    auto p = table().position();
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 90.0, 1e-9);
    EXPECT_DOUBLE_EQ(p.value().angle.deg(), sim_.station.table().position_deg);
    EXPECT_EQ(p.value().t, sim_.clock.now());
    EXPECT_FALSE(p.value().trigger.has_value());
    auto s = table().status();
    ASSERT_TRUE(s);
    EXPECT_TRUE(s.value().in_position);
    EXPECT_FALSE(s.value().moving);
}

TEST_P(ModbusTurntableTest, ZeroThenMoveBy) {
    // 30° at 60 °/s: 30 = v²/a exactly, so accelerate 0.5 s and brake 0.5 s: 1 s.
    ASSERT_TRUE(table().move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0)));
    sim_.clock.sleep_for(1s);
    ASSERT_TRUE(table().zero());
    auto p0 = table().position();
    ASSERT_TRUE(p0);
    EXPECT_NEAR(p0.value().angle.deg(), 0.0, 1e-9);
    // The true angle is still 30° (the zero only moves the reference).
    EXPECT_NEAR(sim_.station.truth().table_true_deg, 30.0, 1e-9);
    // 10° < v²/a = 30°: triangular, v_peak = √(10·120) ≈ 34.6 °/s, 2·0.289 s ≈ 0.58 s < 1 s.
    ASSERT_TRUE(table().move_by(Angle::degrees(10.0), AngularRate::deg_per_s(60.0)));
    sim_.clock.sleep_for(1s);
    auto p = table().position();
    ASSERT_TRUE(p);
    EXPECT_NEAR(p.value().angle.deg(), 10.0, 1e-9);
    EXPECT_NEAR(sim_.station.truth().table_true_deg, 40.0, 1e-9);
    EXPECT_EQ(sim_.station.truth().moves, 2U);
}

TEST_P(ModbusTurntableTest, SpinThenStop) {
    ASSERT_TRUE(table().spin(AngularRate::deg_per_s(12.0)));
    // 12 °/s is reached after 12/120 = 0.1 s; 1 s later the rate register says 12.
    sim_.clock.sleep_for(1s);
    EXPECT_NEAR(sim_.station.table().rate_deg_s, 12.0, 1e-9);
    ASSERT_TRUE(table().stop());
    sim_.clock.sleep_for(1s);  // braking takes 0.1 s
    auto s = table().status();
    ASSERT_TRUE(s);
    EXPECT_FALSE(s.value().moving);
    EXPECT_EQ(sim_.station.table().rate_deg_s, 0.0);
}

// docs/protocols.md "Protocols": command_result 1 (here: the local panel) → invalid_state, so the
// driver need not read the remote bit first; 5 (bad request) → invalid_argument. A pointing
// code outside 0…4 is sent as it is, so the controller's own check answers.
TEST_P(ModbusTurntableTest, CommandResultsMapToErrc) {
    sim_.station.set_remote(false);
    auto local = table().move_to(Angle::degrees(10.0), AngularRate::deg_per_s(10.0));
    ASSERT_FALSE(local);
    EXPECT_EQ(local.error().code, Errc::invalid_state);
    EXPECT_NE(local.error().message.find("command_result 1"), std::string::npos);
    EXPECT_TRUE(table().stop());
    sim_.station.set_remote(true);
    auto bad = table().set_pointing(static_cast<Pointing>(7));
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, Errc::invalid_argument);
    EXPECT_NE(bad.error().message.find("command_result 5"), std::string::npos);
    EXPECT_EQ(sim_.station.truth().moves, 0U);
}

TEST_P(ModbusTurntableTest, EmergencyStopRefusesMotionUntilCleared) {
    ASSERT_TRUE(table().emergency_stop());
    auto s = table().status();
    ASSERT_TRUE(s);
    EXPECT_TRUE(s.value().estop);
    EXPECT_TRUE(s.value().fault);
    EXPECT_FALSE(s.value().ready);
    EXPECT_EQ(s.value().fault_code, 2);  // 2: emergency stop
    auto refused = table().move_to(Angle::degrees(10.0), AngularRate::deg_per_s(10.0));
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, Errc::fault);
    EXPECT_EQ(table().zero().error().code, Errc::fault);
    EXPECT_EQ(sim_.station.truth().moves, 0U);
    // The device itself is fine: the link works, only the table is faulted.
    EXPECT_EQ(table().state(), DeviceState::active);

    ASSERT_TRUE(table().clear_fault());
    s = table().status();
    ASSERT_TRUE(s);
    EXPECT_FALSE(s.value().estop);
    EXPECT_FALSE(s.value().fault);
    ASSERT_TRUE(table().move_to(Angle::degrees(10.0), AngularRate::deg_per_s(10.0)));
    EXPECT_EQ(sim_.station.truth().moves, 1U);
}

TEST_P(ModbusTurntableTest, PressedEstopButtonCannotBeClearedUntilReleased) {
    sim_.station.press_estop();
    auto s = table().status();
    ASSERT_TRUE(s);
    EXPECT_TRUE(s.value().estop);
    EXPECT_EQ(table().clear_fault().error().code, Errc::fault);  // the button is still in
    EXPECT_EQ(table().spin(AngularRate::deg_per_s(1.0)).error().code, Errc::fault);
    sim_.station.release_estop();
    ASSERT_TRUE(table().clear_fault());
    EXPECT_TRUE(table().spin(AngularRate::deg_per_s(1.0)));
}

TEST_P(ModbusTurntableTest, PointsItsOwnAxis) {
    AxisPointer* pointer = table().axis_pointer();
    ASSERT_NE(pointer, nullptr);
    ASSERT_TRUE(pointer->set_pointing(Pointing::north));
    auto busy = table().status();
    ASSERT_TRUE(busy);
    EXPECT_TRUE(busy.value().pointing_busy);
    // Re-pointing takes the sim's pointing_time_s = 20 s.
    sim_.clock.sleep_for(20s);
    auto p = table().pointing();
    ASSERT_TRUE(p);
    EXPECT_EQ(p.value(), Pointing::north);
    EXPECT_FALSE(table().status().value().pointing_busy);
}

TEST_P(ModbusTurntableTest, LatchesThePositionAtATrigger) {
    ASSERT_TRUE(table().move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    sim_.clock.sleep_for(2s);  // at rest on 90° (see MoveToReachesTheTarget)
    const auto t_trigger = sim_.clock.now();
    ASSERT_TRUE(table().request_latch(7));
    // The latch is read 1 s later: its host time is still the trigger's.
    sim_.clock.sleep_for(1s);
    PositionLatch* latch = table().position_latch();
    ASSERT_NE(latch, nullptr);
    auto p = latch->latched_position(7);
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 90.0, 1e-9);
    ASSERT_TRUE(p.value().trigger.has_value());
    EXPECT_EQ(*p.value().trigger, 7U);
    EXPECT_NEAR(seconds_between(t_trigger, p.value().t), 0.0, 1e-6);
}

// latch: hardware on a controller with the latch FIFO (docs/protocols.md "The latch FIFO"):
// the sim's trigger latches the table (coupled), and a window's latches come in one read.
TEST(ModbusTurntableFifo, AWindowsLatchesAreReadInOneRequest) {
    test::SimTable sim{false, LatchMode::hardware};
    ASSERT_TRUE(sim.table->connect());
    ASSERT_TRUE(sim.table->activate());
    LatchFifo* fifo = sim.table->latch_fifo();
    ASSERT_NE(fifo, nullptr);
    EXPECT_EQ(fifo->depth(), 10U);  // gyrocal-sim's latch_fifo_depth
    ASSERT_TRUE(sim.table->move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    // 60 °/s after the 0.5 s ramp at 120 °/s² (15°): 45° at 1.0 s, 51° at 1.1 s, 57° at 1.2 s.
    sim.clock.sleep_for(1s);
    const auto t1 = sim.clock.now();
    for (std::uint32_t id = 1; id <= 3; ++id) {
        sim.station.trigger(id);
        sim.clock.sleep_for(100ms);
    }
    sim.clock.sleep_for(2s);  // at rest on 90°
    const DeviceStats before = sim.table->stats();
    const std::array<std::uint32_t, 4> ids = {1, 2, 3, 99};
    auto got = fifo->latched_positions(ids);
    ASSERT_TRUE(got) << got.error().describe();
    EXPECT_EQ(sim.table->stats().requests - before.requests, 1U);
    ASSERT_EQ(got.value().size(), 4U);
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& p = got.value()[i];
        ASSERT_TRUE(p) << "trigger " << ids[i];
        EXPECT_NEAR(p->angle.deg(), 45.0 + 6.0 * static_cast<double>(i), 1e-9);
        EXPECT_EQ(p->trigger, ids[i]);
        EXPECT_EQ(p->in_position, false);  // moving: bit 2 at 0 in each latch's status
        // Dated by the controller's clock: the latch's age before the read.
        EXPECT_NEAR(seconds_between(t1, p->t), 0.1 * static_cast<double>(i), 1e-6);
    }
    EXPECT_FALSE(got.value()[3]);  // never triggered
}

TEST(ModbusTurntableFifo, ACommandLatchKeepsTheSingleLatchRegisters) {
    test::SimTable sim{false, LatchMode::command};
    ASSERT_TRUE(sim.table->connect());
    EXPECT_EQ(sim.table->latch_fifo(), nullptr);
}

TEST_P(ModbusTurntableTest, ALatchNeverTakenTimesOut) {
    const auto t0 = sim_.clock.now();
    auto p = table().latched_position(99);
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().code, Errc::timeout);
    // It waited command_timeout_ms = 500 ms of station time, in 10 ms polls.
    EXPECT_GE(seconds_between(t0, sim_.clock.now()), 0.5);
    EXPECT_LT(seconds_between(t0, sim_.clock.now()), 0.52);
}

TEST_P(ModbusTurntableTest, DroppedReplyReconnectsAndTheReadSucceeds) {
    const DeviceStats before = table().stats();
    sim_.faults.drop_replies = 1;
    auto p = table().position();
    ASSERT_TRUE(p) << p.error().describe();
    // One timeout → the link is closed and reopened at once (1 reconnect) → the read is sent
    // again (1 retry) and answered: 2 requests, 1 error.
    const DeviceStats d = since(before);
    EXPECT_EQ(d.timeouts, 1U);
    EXPECT_EQ(d.reconnects, 1U);
    EXPECT_EQ(d.retries, 1U);
    EXPECT_EQ(d.requests, 2U);
    EXPECT_EQ(d.errors, 1U);
    EXPECT_TRUE(table().position());  // and the link stays up
    EXPECT_EQ(since(before).reconnects, 1U);
}

TEST_P(ModbusTurntableTest, ExceptionReplyIsRetried) {
    const DeviceStats before = table().stats();
    sim_.faults.exception_replies = 1;
    auto s = table().status();
    ASSERT_TRUE(s) << s.error().describe();
    EXPECT_TRUE(s.value().ready);
    // SLAVE_OR_SERVER_BUSY once, then the answer on the same link: 1 retry, no reconnect.
    const DeviceStats d = since(before);
    EXPECT_EQ(d.retries, 1U);
    EXPECT_EQ(d.errors, 1U);
    EXPECT_EQ(d.reconnects, 0U);
    EXPECT_EQ(d.timeouts, 0U);
}

TEST_P(ModbusTurntableTest, BusyReplyToAMoveExecutesItOnce) {
    const DeviceStats before = table().stats();
    sim_.faults.exception_replies = 1;  // the command block write is answered "busy"
    ASSERT_TRUE(table().move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    EXPECT_EQ(since(before).retries, 1U);
    EXPECT_EQ(sim_.station.truth().moves, 1U);
}

TEST_P(ModbusTurntableTest, ExhaustedRetriesAreAProtocolError) {
    // retries = 3: four attempts, all answered "busy".
    sim_.faults.exception_replies = 4;
    const DeviceStats before = table().stats();
    auto p = table().position();
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().code, Errc::protocol);
    EXPECT_EQ(since(before).retries, 3U);
    EXPECT_EQ(since(before).errors, 4U);
    EXPECT_TRUE(table().position());
}

TEST_P(ModbusTurntableTest, SilentControllerBacksOffThenRecovers) {
    const DeviceStats before = table().stats();
    sim_.faults.silent = true;
    auto p = table().position();
    ASSERT_FALSE(p);
    EXPECT_EQ(p.error().code, Errc::timeout);
    // Timeout → reopen at once (1 reconnect) → resend (1 retry) → timeout again: the second
    // failure closes the link for the initial backoff of 100 ms.
    DeviceStats d = since(before);
    EXPECT_EQ(d.timeouts, 2U);
    EXPECT_EQ(d.reconnects, 1U);
    EXPECT_EQ(d.retries, 1U);
    EXPECT_EQ(d.requests, 2U);
    // Meanwhile a request fails at once, sending nothing: no third timeout.
    auto fast = table().status();
    ASSERT_FALSE(fast);
    EXPECT_EQ(fast.error().code, Errc::io);
    EXPECT_EQ(since(before).requests, 2U);
    EXPECT_EQ(since(before).timeouts, 2U);

    sim_.faults.silent = false;
    sim_.clock.sleep_for(100ms);
    p = table().position();
    ASSERT_TRUE(p) << p.error().describe();
    d = since(before);
    EXPECT_EQ(d.reconnects, 2U);
    EXPECT_EQ(d.requests, 3U);
}

TEST_P(ModbusTurntableTest, BackoffDoublesAndIsCapped) {
    sim_.faults.silent = true;
    // Failures 1, 2 in the first call; the backoff after failure n ≥ 2 is
    // min(100 ms · 2^(n−2), 400 ms): 100, 200, 400, 400.
    ASSERT_FALSE(table().position());
    for (const auto wait : {100ms, 200ms, 400ms, 400ms}) {
        EXPECT_EQ(table().position().error().code, Errc::io) << "still backing off";
        sim_.clock.sleep_for(wait - 1ms);
        EXPECT_EQ(table().position().error().code, Errc::io) << "1 ms short of " << wait.count();
        sim_.clock.sleep_for(1ms);
        EXPECT_EQ(table().position().error().code, Errc::timeout) << "after " << wait.count();
    }
    sim_.faults.silent = false;
    sim_.clock.sleep_for(400ms);
    EXPECT_TRUE(table().position());
}

INSTANTIATE_TEST_SUITE_P(Transports, ModbusTurntableTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                             return p.param ? "Rtu" : "Tcp";
                         });

// TCP only: on RTU the late reply would reach the reopened line (the same wire), where it is
// indistinguishable from the answer to the resent block.
TEST(ModbusTurntableTcp, RetriedMoveAfterATimeoutExecutesOnce) {
    test::SimTable sim_(false);
    ASSERT_TRUE(sim_.table->connect());
    ASSERT_TRUE(sim_.table->activate());
    ModbusTurntable& t = *sim_.table;
    const DeviceStats before = t.stats();
    const std::uint64_t served = sim_.server->requests();
    // The controller applies the command block 300 ms late, after the driver's 200 ms
    // timeout: the driver reconnects and resends the block with the same cmd_seq, which the
    // controller does not execute again. The delay is lifted once the first write is in.
    sim_.faults.delay_ms = 300;
    std::thread lift([&] {
        while (sim_.server->requests() == served) {
            std::this_thread::sleep_for(1ms);
        }
        std::this_thread::sleep_for(50ms);  // the server has read delay_ms by now
        sim_.faults.delay_ms = 0;
    });
    auto r = t.move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0));
    lift.join();
    ASSERT_TRUE(r) << r.error().describe();
    const DeviceStats d = delta(before, t.stats());
    EXPECT_EQ(d.timeouts, 1U);
    EXPECT_EQ(d.reconnects, 1U);
    EXPECT_EQ(d.retries, 1U);
    EXPECT_EQ(sim_.station.truth().moves, 1U);
    sim_.clock.sleep_for(2s);
    EXPECT_NEAR(t.position().value().angle.deg(), 90.0, 1e-9);
}

// RTU only: a reply with a bad CRC.
TEST(ModbusTurntableRtu, CrcErrorIsRetried) {
    test::SimTable sim(true);
    ASSERT_TRUE(sim.table->connect());
    ASSERT_TRUE(sim.table->activate());
    const DeviceStats before = sim.table->stats();
    sim.faults.corrupt_replies = 1;
    auto p = sim.table->position();
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 0.0, 1e-12);
    const DeviceStats after = sim.table->stats();
    // EMBBADCRC once, then the answer on the same link: 1 retry, no timeout, no reconnect.
    EXPECT_EQ(after.retries - before.retries, 1U);
    EXPECT_EQ(after.errors - before.errors, 1U);
    EXPECT_EQ(after.timeouts - before.timeouts, 0U);
    EXPECT_EQ(after.reconnects - before.reconnects, 0U);
}

TEST(ModbusTurntableLink, UnreachableControllerFailsTheConnect) {
    VirtualClock clock;
    TurntableConfig config;
    config.link = test::quick_link();
    config.link.transport = Transport::rtu;
    config.link.device = "/nonexistent/ttyUSB9";
    config.map = protocol::load_register_map(test::kMaps + "turntable-modbus.yaml");
    auto lines = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(8);
    auto logger = std::make_shared<spdlog::logger>("turntable", lines);
    logger->set_level(spdlog::level::debug);
    ModbusTurntable table("turntable", std::move(config), clock, logger);
    auto r = table.connect();
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_NE(r.error().message.find("/nonexistent/ttyUSB9"), std::string::npos);
    EXPECT_EQ(table.state(), DeviceState::unconfigured);
    // The failure also goes to the device's logger, naming the endpoint (and not the device
    // again: the logger's name does), at debug level only: it is returned, and its caller
    // reports it (issue 16.5: as a warning too, gyrocal run printed it twice).
    const auto logged = lines->last_raw();
    ASSERT_EQ(logged.size(), 1U);
    EXPECT_EQ(logged[0].level, spdlog::level::debug);
    const std::string text{logged[0].payload.data(), logged[0].payload.size()};
    EXPECT_EQ(text.rfind("cannot open rtu /nonexistent/ttyUSB9 ", 0), 0U) << text;
}

// A vendor map whose cmd_target_deg is int32 millidegrees holds ±2147483.647° at most: a
// target of 3,000,000° (3·10⁹ m° > 2³¹ − 1) is refused by the driver as invalid_argument,
// before anything is written.
TEST(ModbusTurntableTcp, ATargetTheVendorMapCannotHoldIsABadArgument) {
    test::SimTable sim(false);
    std::ifstream in(test::kMaps + "turntable-modbus.yaml");
    std::string text;
    for (std::string line; std::getline(in, line);) {
        text += line + "\n";
    }
    const std::string from = "name: cmd_target_deg, address: 100, type: float64, order: big,";
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, from.size(),
                 "name: cmd_target_deg, address: 100, type: int32, order: big, scale: 0.001,");
    TurntableConfig config;
    config.link = test::quick_link();
    config.link.port = sim.server->port();
    config.map = protocol::parse_register_map(text, "vendor.yaml");
    config.poll_interval_ms = 10;
    config.command_timeout_ms = 500;
    ModbusTurntable table("turntable", std::move(config), sim.clock);
    ASSERT_TRUE(table.connect());
    ASSERT_TRUE(table.activate());
    auto r = table.move_to(Angle::degrees(3'000'000.0), AngularRate::deg_per_s(10.0));
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, Errc::invalid_argument);
    EXPECT_NE(r.error().message.find("cmd_target_deg"), std::string::npos) << r.error().message;
    EXPECT_EQ(sim.station.truth().moves, 0U);
    table.disconnect();
}

TEST(ModbusTurntableLink, MapWithoutACommandFieldIsRefused) {
    VirtualClock clock;
    TurntableConfig config;
    config.map = protocol::parse_register_map(
        "name: bare\nregisters:\n  - { name: status, address: 0, type: uint16 }\n", "bare.yaml");
    EXPECT_THROW(ModbusTurntable("turntable", std::move(config), clock), std::invalid_argument);
}

}  // namespace
}  // namespace gyrocal::drivers::modbus
