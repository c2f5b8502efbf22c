// modbus-env against the simulator's environment sensor over Modbus RTU on a pty.

#include "gyrocal/drivers/modbus/modbus_env.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "modbus_test_support.hpp"

namespace gyrocal::drivers::modbus {
namespace {

using namespace std::chrono_literals;

class ModbusEnvTest : public ::testing::Test {
  protected:
    static sim::SimParams params() {
        sim::SimParams p = sim::test::quiet_params();
        p.environment.temperature_c = 20.37;
        p.environment.temperature_drift_c_h = 0.0;
        p.environment.temperature_swing_c = 0.0;
        p.environment.humidity_pct = 45.5;
        p.environment.humidity_drift_pct_h = 0.0;
        return p;
    }
    void SetUp() override {
        server_->start();
        EnvironmentConfig config;
        config.link = test::quick_link();
        config.link.transport = Transport::rtu;
        config.link.device = server_->endpoint();
        config.link.unit_id = 2;
        config.map = protocol::load_register_map(test::kMaps + "env-modbus.yaml");
        sensor_ =
            std::make_unique<ModbusEnvironmentSensor>("environment", std::move(config), clock_);
        ASSERT_TRUE(sensor_->connect());
    }
    void TearDown() override {
        sensor_->disconnect();
        server_->stop();
    }

    VirtualClock clock_;
    sim::SimStation station_{params(), clock_};
    sim::EnvironmentRegisters regs_{station_,
                                    protocol::load_register_map(test::kMaps + "env-modbus.yaml")};
    sim::LinkFaults faults_;
    std::unique_ptr<sim::ModbusServer> server_ = sim::ModbusServer::rtu(regs_, faults_, 2);
    std::unique_ptr<ModbusEnvironmentSensor> sensor_;
};

TEST_F(ModbusEnvTest, TemperatureAndHumidity) {
    auto r = sensor_->read();
    ASSERT_TRUE(r) << r.error().describe();
    // 20.37 °C travels as 2037 × 0.01, 45.5 % as 4550 × 0.01.
    EXPECT_NEAR(r.value().temperature_c, 20.37, 1e-9);
    EXPECT_NEAR(r.value().humidity_pct, 45.5, 1e-9);
    EXPECT_EQ(r.value().t, clock_.now());
    // A +2 °C step held for 100 s: 22.37 °C.
    station_.add_temperature_excursion(2.0, 0.0, 100.0);
    clock_.sleep_for(1s);
    r = sensor_->read();
    ASSERT_TRUE(r);
    EXPECT_NEAR(r.value().temperature_c, 22.37, 1e-9);
}

TEST_F(ModbusEnvTest, CrcErrorIsRetried) {
    const DeviceStats before = sensor_->stats();
    faults_.corrupt_replies = 1;
    auto r = sensor_->read();
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_NEAR(r.value().humidity_pct, 45.5, 1e-9);
    EXPECT_EQ(sensor_->stats().retries - before.retries, 1U);
    EXPECT_EQ(sensor_->stats().reconnects - before.reconnects, 0U);
}

TEST_F(ModbusEnvTest, DroppedReplyReconnects) {
    const DeviceStats before = sensor_->stats();
    faults_.drop_replies = 1;
    auto r = sensor_->read();
    ASSERT_TRUE(r) << r.error().describe();
    EXPECT_EQ(sensor_->stats().timeouts - before.timeouts, 1U);
    EXPECT_EQ(sensor_->stats().reconnects - before.reconnects, 1U);
}

}  // namespace
}  // namespace gyrocal::drivers::modbus
