// The turntable and environment sensor over Modbus TCP and RTU, driven by libmodbus's own
// client calls: what a third-party Modbus tool would see.

#include "gyrocal/sim/modbus_server.hpp"

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "gyrocal/api/protocol/register_map.hpp"
#include "quiet_params.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;

const std::string kMaps = std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/";

// Big-endian words to a double, written out independently of the project's codec.
double float64_be(const std::uint16_t* w) {
    const std::uint64_t bits = (std::uint64_t{w[0]} << 48U) | (std::uint64_t{w[1]} << 32U) |
                               (std::uint64_t{w[2]} << 16U) | std::uint64_t{w[3]};
    double d = 0.0;
    std::memcpy(&d, &bits, sizeof d);
    return d;
}

// The command block 100…110 for move_to(target, rate) with sequence number seq.
// 90.0 = 1.40625·2⁶ → 0x4056800000000000; 60.0 = 1.875·2⁵ → 0x404E000000000000.
std::array<std::uint16_t, 11> move_90_at_60(std::uint16_t seq) {
    return {0x4056, 0x8000, 0, 0, 0x404E, 0, 0, 0, /*pointing*/ 0, /*move_to*/ 1, seq};
}

class ModbusTcp : public ::testing::Test {
  protected:
    void SetUp() override {
        server_ = ModbusServer::tcp(device_, faults_, "127.0.0.1", 0);
        server_->start();
        client_ = modbus_new_tcp("127.0.0.1", server_->port());
        ASSERT_NE(client_, nullptr);
        modbus_set_response_timeout(client_, 0, 300000);  // 300 ms
        ASSERT_EQ(modbus_connect(client_), 0) << modbus_strerror(errno);
    }
    void TearDown() override {
        modbus_close(client_);
        modbus_free(client_);
        server_->stop();
    }
    int read(int address, int count, std::uint16_t* out) {
        return modbus_read_registers(client_, address, count, out);
    }

    VirtualClock clock_;
    SimStation station_{test::quiet_params(), clock_};
    TurntableRegisters device_{station_,
                               protocol::load_register_map(kMaps + "turntable-modbus.yaml")};
    LinkFaults faults_;
    std::unique_ptr<ModbusServer> server_;
    modbus_t* client_ = nullptr;
};

TEST_F(ModbusTcp, StatusOfAnIdleTable) {
    std::uint16_t regs[2] = {};
    ASSERT_EQ(read(0, 2, regs), 2) << modbus_strerror(errno);
    // Ready (bit 0, 1) + in position (bit 2, 4) + remote (bit 5, 32) = 37; no fault.
    EXPECT_EQ(regs[0], 37);
    EXPECT_EQ(regs[1], 0);
}

TEST_F(ModbusTcp, MoveCommandRunsOncePerSequenceNumber) {
    auto block = move_90_at_60(1);
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    std::uint16_t ack[2] = {};
    ASSERT_EQ(read(15, 2, ack), 2);
    EXPECT_EQ(ack[0], 0);  // command_result ok
    EXPECT_EQ(ack[1], 1);  // command_ack = seq
    std::uint16_t status = 0;
    ASSERT_EQ(read(0, 1, &status), 1);
    EXPECT_EQ(status & 0x2U, 0x2U);  // moving
    // 90° at 60 °/s with 120 °/s²: 0.5 + 1 + 0.5 = 2 s.
    clock_.sleep_for(2s);
    std::uint16_t pos[4] = {};
    ASSERT_EQ(read(2, 4, pos), 4);
    EXPECT_NEAR(float64_be(pos), 90.0, 1e-12);
    // The same block again (a retry) does not move the table a second time.
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    ASSERT_EQ(read(0, 1, &status), 1);
    EXPECT_EQ(status & 0x2U, 0U);
    EXPECT_EQ(station_.truth().moves, 1U);
}

TEST_F(ModbusTcp, MillidegreeViewAsAnInt32) {
    auto block = move_90_at_60(1);
    block[0] = 0x4040;  // 32.0 = 1·2⁵ → 0x4040000000000000
    block[1] = 0;
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    clock_.sleep_for(5s);
    std::uint16_t mdeg[2] = {};
    ASSERT_EQ(read(35, 2, mdeg), 2);
    // 32° = 32000 m° = 0x00007D00.
    EXPECT_EQ(mdeg[0], 0);
    EXPECT_EQ(mdeg[1], 0x7D00);
}

TEST_F(ModbusTcp, RefusedCommandReportsItsResult) {
    auto block = move_90_at_60(1);
    block[4] = 0x4080;  // rate 512 °/s = 2⁹ → 0x4080000000000000, beyond 300
    block[5] = 0;
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    std::uint16_t ack[2] = {};
    ASSERT_EQ(read(15, 2, ack), 2);
    EXPECT_EQ(ack[0], 1);  // invalid state
    EXPECT_EQ(ack[1], 1);
}

TEST_F(ModbusTcp, WritingAReadOnlyRegisterIsAnIllegalAddress) {
    const std::uint16_t v = 5;
    EXPECT_EQ(modbus_write_register(client_, 2, v), -1);
    EXPECT_EQ(errno, EMBXILADD);
}

TEST_F(ModbusTcp, InjectedExceptionReply) {
    faults_.exception_replies = 1;
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);
    EXPECT_EQ(errno, EMBXSBUSY);
    EXPECT_EQ(read(0, 1, &r), 1);  // only the one
}

TEST_F(ModbusTcp, DroppedReplyTimesOut) {
    faults_.drop_replies = 1;
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);
    EXPECT_EQ(errno, ETIMEDOUT);
}

TEST_F(ModbusTcp, DelayedReplyTimesOutTheClient) {
    faults_.delay_ms = 500;  // beyond the client's 300 ms
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);
    EXPECT_EQ(errno, ETIMEDOUT);
}

TEST_F(ModbusTcp, CorruptReplyIsRejected) {
    faults_.corrupt_replies = 1;
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);  // wrong transaction id
}

TEST_F(ModbusTcp, CorruptWriteAcknowledgementStillExecutesOnce) {
    // The command arrives intact and runs; only its acknowledgement is damaged. The client's
    // retry with the same cmd_seq must not run it again.
    faults_.corrupt_replies = 1;
    auto block = move_90_at_60(1);
    EXPECT_EQ(modbus_write_registers(client_, 100, 11, block.data()), -1);
    modbus_flush(client_);
    EXPECT_EQ(station_.truth().moves, 1U);
    EXPECT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    EXPECT_EQ(station_.truth().moves, 1U);
}

TEST_F(ModbusTcp, ClosedConnectionThenReconnect) {
    faults_.close_next = 1;
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);
    modbus_close(client_);
    ASSERT_EQ(modbus_connect(client_), 0);
    EXPECT_EQ(read(0, 1, &r), 1);
}

TEST_F(ModbusTcp, SilentServerAnswersNothingUntilCleared) {
    faults_.silent = true;
    std::uint16_t r = 0;
    EXPECT_EQ(read(0, 1, &r), -1);
    EXPECT_EQ(errno, ETIMEDOUT);
    faults_.silent = false;
    modbus_flush(client_);
    modbus_close(client_);
    ASSERT_EQ(modbus_connect(client_), 0);
    EXPECT_EQ(read(0, 1, &r), 1);
}

TEST_F(ModbusTcp, EstopTripsTheFaultBits) {
    station_.press_estop();
    std::uint16_t regs[2] = {};
    ASSERT_EQ(read(0, 2, regs), 2);
    // Fault (bit 3, 8) + e-stop (bit 4, 16) + remote (32) + in position (4) = 60; code 2.
    EXPECT_EQ(regs[0], 60);
    EXPECT_EQ(regs[1], 2);
}

TEST_F(ModbusTcp, StallIsSeenAsMovingThenAFollowingError) {
    auto block = move_90_at_60(1);
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    clock_.sleep_for(1s);
    station_.inject_stall();
    clock_.sleep_for(1s);
    std::uint16_t regs[2] = {};
    ASSERT_EQ(read(0, 2, regs), 2);
    // Still "moving" (bit 1) and not in position, no fault yet: 2 + 32 (remote) = 34.
    EXPECT_EQ(regs[0], 34);
    clock_.sleep_for(2s);  // 2 s after the stall: following error
    ASSERT_EQ(read(0, 2, regs), 2);
    // Fault (8) + remote (32) = 40, code 3.
    EXPECT_EQ(regs[0], 40);
    EXPECT_EQ(regs[1], 3);
}

TEST_F(ModbusTcp, ShortOfPositionIsSeenInStatusAndPosition) {
    station_.inject_short_of_position(5.0);
    auto block = move_90_at_60(1);
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    clock_.sleep_for(3s);
    std::uint16_t regs[6] = {};
    ASSERT_EQ(read(0, 6, regs), 6);
    // Ready (1) + remote (32) = 33: at rest but not in position (5″ short, window 0.5″).
    EXPECT_EQ(regs[0], 33);
    EXPECT_NEAR((90.0 - float64_be(regs + 2)) * 3600.0, 5.0, 1e-6);
}

class ModbusRtu : public ::testing::Test {
  protected:
    void SetUp() override {
        server_ = ModbusServer::rtu(device_, faults_, 1);
        server_->start();
        client_ = modbus_new_rtu(server_->endpoint().c_str(), 115200, 'N', 8, 1);
        ASSERT_NE(client_, nullptr);
        modbus_set_slave(client_, 1);
        modbus_set_response_timeout(client_, 0, 300000);
        ASSERT_EQ(modbus_connect(client_), 0) << modbus_strerror(errno);
    }
    void TearDown() override {
        modbus_close(client_);
        modbus_free(client_);
        server_->stop();
    }
    VirtualClock clock_;
    SimStation station_{test::quiet_params(), clock_};
    TurntableRegisters device_{station_,
                               protocol::load_register_map(kMaps + "turntable-modbus.yaml")};
    LinkFaults faults_;
    std::unique_ptr<ModbusServer> server_;
    modbus_t* client_ = nullptr;
};

TEST_F(ModbusRtu, ReadsAndCommandsOverThePty) {
    std::uint16_t status = 0;
    ASSERT_EQ(modbus_read_registers(client_, 0, 1, &status), 1) << modbus_strerror(errno);
    EXPECT_EQ(status, 37);
    auto block = move_90_at_60(1);
    ASSERT_EQ(modbus_write_registers(client_, 100, 11, block.data()), 11);
    clock_.sleep_for(3s);
    std::uint16_t pos[4] = {};
    ASSERT_EQ(modbus_read_registers(client_, 2, 4, pos), 4);
    EXPECT_NEAR(float64_be(pos), 90.0, 1e-12);
}

TEST_F(ModbusRtu, CorruptCrcIsDetectedByTheClient) {
    faults_.corrupt_replies = 1;
    std::uint16_t status = 0;
    EXPECT_EQ(modbus_read_registers(client_, 0, 1, &status), -1);
    EXPECT_EQ(errno, EMBBADCRC);
    modbus_flush(client_);
    EXPECT_EQ(modbus_read_registers(client_, 0, 1, &status), 1);
}

TEST_F(ModbusRtu, CorruptCrcOnAWriteAcknowledgement) {
    faults_.corrupt_replies = 1;
    auto block = move_90_at_60(1);
    EXPECT_EQ(modbus_write_registers(client_, 100, 11, block.data()), -1);
    EXPECT_EQ(errno, EMBBADCRC);
    EXPECT_EQ(station_.truth().moves, 1U);
}

TEST_F(ModbusRtu, OtherUnitsAreIgnored) {
    modbus_set_slave(client_, 9);
    std::uint16_t status = 0;
    EXPECT_EQ(modbus_read_registers(client_, 0, 1, &status), -1);
    EXPECT_EQ(errno, ETIMEDOUT);
}

TEST(EnvironmentRtu, TemperatureAndHumidityInHundredths) {
    VirtualClock clock;
    SimParams p = test::quiet_params();
    p.environment.temperature_c = 20.37;
    p.environment.temperature_drift_c_h = 0.0;
    p.environment.temperature_swing_c = 0.0;
    p.environment.humidity_pct = 45.5;
    p.environment.humidity_drift_pct_h = 0.0;
    SimStation station(p, clock);
    EnvironmentRegisters device(station, protocol::load_register_map(kMaps + "env-modbus.yaml"));
    LinkFaults faults;
    auto server = ModbusServer::rtu(device, faults, 2);
    server->start();
    modbus_t* c = modbus_new_rtu(server->endpoint().c_str(), 115200, 'N', 8, 1);
    modbus_set_slave(c, 2);
    modbus_set_response_timeout(c, 0, 300000);
    ASSERT_EQ(modbus_connect(c), 0);
    std::uint16_t regs[2] = {};
    ASSERT_EQ(modbus_read_registers(c, 0, 2, regs), 2) << modbus_strerror(errno);
    // 20.37 °C → 2037; 45.5 % → 4550.
    EXPECT_EQ(regs[0], 2037);
    EXPECT_EQ(regs[1], 4550);
    station.add_temperature_excursion(2.0, 0.0, 100.0);  // out of 20 ± 1 °C at once
    clock.sleep_for(1s);
    ASSERT_EQ(modbus_read_registers(c, 0, 1, regs), 1);
    EXPECT_EQ(regs[0], 2237);
    modbus_close(c);
    modbus_free(c);
    server->stop();
}

}  // namespace
}  // namespace gyrocal::sim
