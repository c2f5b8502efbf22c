// modbus-turntable's one round trip (issue 24.4, docs/protocols.md "One round trip"): a
// command and its outcome, a latch and its latched position, in one function-23 request; the
// fallback to function 16 and one read of the state block where the controller refuses 23;
// and the in-position bit read with every latch. Counted on the simulator's server and checked
// against its true state, over Modbus TCP and RTU.

#include <gtest/gtest.h>

#include <chrono>

#include "gyrocal/drivers/modbus/modbus_turntable.hpp"
#include "modbus_test_support.hpp"

namespace gyrocal::drivers::modbus {
namespace {

using namespace std::chrono_literals;

class ModbusRoundTripTest : public ::testing::TestWithParam<bool> {
  protected:
    void SetUp() override {
        ASSERT_TRUE(sim_.table->connect()) << "connect";
        ASSERT_TRUE(sim_.table->activate());
    }
    ModbusTurntable& table() { return *sim_.table; }
    // Moves to `deg` at 60 °/s and waits until at rest (a 90° move takes 2 s: 0.5 s at
    // 120 °/s², 1 s cruising, 0.5 s braking).
    void at_rest_on(double deg) {
        ASSERT_TRUE(table().move_to(Angle::degrees(deg), AngularRate::deg_per_s(60.0)));
        sim_.clock.sleep_for(3s);
    }

    test::SimTable sim_{GetParam()};
};

TEST_P(ModbusRoundTripTest, ALatchIsOneRequestAndItsReplyCarriesThePosition) {
    at_rest_on(90.0);
    const std::uint64_t served = sim_.server->requests();
    const auto t_trigger = sim_.clock.now();
    ASSERT_TRUE(table().request_latch(11));
    auto p = table().latched_position(11);
    ASSERT_TRUE(p) << p.error().describe();
    // One request on the wire for the latch and its read-back (it was three: the write, the
    // command_ack read, the latch read).
    EXPECT_EQ(sim_.server->requests() - served, 1U);
    // The simulator's own latch, read on its side of the link.
    const auto truth = sim_.station.table_latch();
    ASSERT_TRUE(truth.has_value());
    EXPECT_EQ(truth->trigger_id, 11U);
    EXPECT_DOUBLE_EQ(p.value().angle.deg(), truth->position_deg);
    EXPECT_NEAR(p.value().angle.deg(), 90.0, 1e-9);
    ASSERT_TRUE(p.value().trigger.has_value());
    EXPECT_EQ(*p.value().trigger, 11U);
    ASSERT_TRUE(p.value().in_position.has_value());
    EXPECT_TRUE(*p.value().in_position);
    EXPECT_NEAR(seconds_between(t_trigger, p.value().t), 0.0, 1e-6);
}

TEST_P(ModbusRoundTripTest, ACommandIsOneRequest) {
    const std::uint64_t served = sim_.server->requests();
    ASSERT_TRUE(table().move_to(Angle::degrees(30.0), AngularRate::deg_per_s(60.0)));
    EXPECT_EQ(sim_.server->requests() - served, 1U);
    EXPECT_EQ(sim_.station.truth().moves, 1U);
    // A refused command says so from the same reply: a move while moving, command_result 1.
    auto refused = table().move_to(Angle::degrees(60.0), AngularRate::deg_per_s(60.0));
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, Errc::invalid_state);
    EXPECT_EQ(sim_.server->requests() - served, 2U);
}

TEST_P(ModbusRoundTripTest, AControllerWithoutFunction23FallsBackToTwoRequests) {
    at_rest_on(45.0);
    sim_.faults.no_write_read = true;
    std::uint64_t served = sim_.server->requests();
    ASSERT_TRUE(table().request_latch(5));
    auto p = table().latched_position(5);
    ASSERT_TRUE(p) << p.error().describe();
    // The refused 23 (exception 01, nothing written), then 16 and one read of 0–30.
    EXPECT_EQ(sim_.server->requests() - served, 3U);
    EXPECT_DOUBLE_EQ(p.value().angle.deg(), sim_.station.table_latch()->position_deg);
    EXPECT_EQ(sim_.station.table_latch()->trigger_id, 5U);
    // From then on two requests a latch: the driver does not try 23 again.
    served = sim_.server->requests();
    ASSERT_TRUE(table().request_latch(6));
    p = table().latched_position(6);
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_EQ(sim_.server->requests() - served, 2U);
    EXPECT_EQ(*p.value().trigger, 6U);
}

TEST_P(ModbusRoundTripTest, ALatchDuringAMoveShowsTheTableOutOfPosition) {
    ASSERT_TRUE(table().move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    sim_.clock.sleep_for(1s);  // half way: 0.5 s accelerating (15°) and 0.5 s cruising (30°)
    ASSERT_TRUE(table().request_latch(3));
    auto p = table().latched_position(3);
    ASSERT_TRUE(p) << p.error().describe();
    ASSERT_TRUE(p.value().in_position.has_value());
    EXPECT_FALSE(*p.value().in_position);
    EXPECT_NEAR(p.value().angle.deg(), 45.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Transports, ModbusRoundTripTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) {
                             return p.param ? "Rtu" : "Tcp";
                         });

}  // namespace
}  // namespace gyrocal::drivers::modbus
