// The turntable and environment sensor over Modbus TCP and RTU, driven by libmodbus's own
// client calls: what a third-party Modbus tool would see.

#include "gyrocal/sim/modbus_server.hpp"

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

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

// A double as four big-endian words, the inverse of float64_be.
void be_words(double d, std::uint16_t* w) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &d, sizeof d);
    for (int i = 3; i >= 0; --i) {
        w[i] = static_cast<std::uint16_t>(bits & 0xFFFFU);
        bits >>= 16U;
    }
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
    // Writes the whole block 100…112 and returns command_result once command_ack = seq.
    int command(int code, double target, double rate, std::uint16_t seq, int pointing = 0,
                std::uint32_t trigger = 0) {
        std::array<std::uint16_t, 13> block{};
        be_words(target, block.data());
        be_words(rate, block.data() + 4);
        block[8] = static_cast<std::uint16_t>(pointing);
        block[9] = static_cast<std::uint16_t>(code);
        block[10] = seq;
        block[11] = static_cast<std::uint16_t>(trigger >> 16U);
        block[12] = static_cast<std::uint16_t>(trigger & 0xFFFFU);
        if (modbus_write_registers(client_, 100, 13, block.data()) != 13) {
            return -1;
        }
        std::uint16_t ack[2] = {};
        if (read(15, 2, ack) != 2 || ack[1] != seq) {
            return -2;
        }
        return static_cast<std::int16_t>(ack[0]);
    }
    std::uint16_t status() {
        std::uint16_t v = 0xFFFF;
        (void)read(0, 1, &v);
        return v;
    }
    double float64_at(int address) {
        std::uint16_t w[4] = {};
        return read(address, 4, w) == 4 ? float64_be(w) : -1e300;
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
    EXPECT_EQ(ack[0], 5);  // bad request: a rate no state makes acceptable
    EXPECT_EQ(ack[1], 1);
    // A good move, then another while the first runs: invalid state.
    ASSERT_EQ(command(1, 90.0, 60.0, 2), 0);
    EXPECT_EQ(command(1, 10.0, 60.0, 3), 1);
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

// docs/protocols.md "Protocols", status bits after a stop, a spin, a zero, and move_by's base.
// Motion at 120 °/s² (quiet params: no positioning or rate error). Status values: 1 ready, 2
// moving, 4 in position, 32 remote.
TEST_F(ModbusTcp, StatusAfterAStopASpinAndAZeroAndMoveByItsBase) {
    ASSERT_EQ(command(1, 90.0, 60.0, 1), 0);  // move_to 90 at 60
    clock_.sleep_for(1s);  // ramp 0.5 s (15°) + 0.5 s at 60 °/s (30°): at 45°, 60 °/s
    ASSERT_EQ(command(4, 0.0, 0.0, 2), 0);  // stop
    EXPECT_EQ(status(), 2 + 32);            // braking: moving, not ready
    clock_.sleep_for(1s);                   // 0.5 s of braking: 45 + ½·60·0.5 = 60°
    EXPECT_EQ(status(), 1 + 32);            // at rest, ready, not in position (cut short)
    EXPECT_NEAR(float64_at(2), 60.0, 1e-9);
    EXPECT_EQ(float64_at(10), 90.0);  // target_deg: a stop leaves it
    // move_by after a cut-short move: from the position, 60 + 10.
    ASSERT_EQ(command(2, 10.0, 60.0, 3), 0);
    EXPECT_NEAR(float64_at(10), 70.0, 1e-9);
    clock_.sleep_for(1s);  // 10° triangular: 2·√(10/120) = 0.58 s
    EXPECT_EQ(status(), 1 + 4 + 32);
    // move_by after a move that ran to its end: from target_deg, 70 + 10.
    ASSERT_EQ(command(2, 10.0, 60.0, 4), 0);
    EXPECT_NEAR(float64_at(10), 80.0, 1e-9);
    clock_.sleep_for(1s);
    EXPECT_NEAR(float64_at(2), 80.0, 1e-9);
    // A spin: moving, neither ready nor in position; after its stop, ready only.
    ASSERT_EQ(command(3, 0.0, 30.0, 5), 0);
    EXPECT_EQ(status(), 2 + 32);
    clock_.sleep_for(1s);
    ASSERT_EQ(command(4, 0.0, 0.0, 6), 0);
    clock_.sleep_for(1s);  // 30/120 = 0.25 s of braking
    EXPECT_EQ(status(), 1 + 32);
    // A zero: position and target 0, in position again.
    ASSERT_EQ(command(7, 0.0, 0.0, 7), 0);
    EXPECT_EQ(status(), 1 + 4 + 32);
    EXPECT_EQ(float64_at(2), 0.0);
    EXPECT_EQ(float64_at(10), 0.0);
}

// Re-pointing: 64 re-pointing + 32 remote, neither ready nor in position, for pointing_time_s
// (20 s); then 37 again and the pointing register reads 1 (north).
TEST_F(ModbusTcp, RePointingClearsReadyAndInPositionUntilItEnds) {
    ASSERT_EQ(command(8, 0.0, 0.0, 1, /*north*/ 1), 0);
    EXPECT_EQ(status(), 64 + 32);
    clock_.sleep_for(19s);
    EXPECT_EQ(status(), 64 + 32);
    clock_.sleep_for(2s);
    EXPECT_EQ(status(), 1 + 4 + 32);
    std::uint16_t pointing = 0;
    ASSERT_EQ(read(14, 1, &pointing), 1);
    EXPECT_EQ(pointing, 1);
}

// The panel's key at local: remote (32) and ready (1) drop, in position (4) stays; every
// command but stop, e-stop and latch answers 1; a bad parameter still answers 5.
TEST_F(ModbusTcp, UnderTheLocalPanelOnlyStopEstopAndLatchAreAccepted) {
    station_.set_remote(false);
    EXPECT_EQ(status(), 4);
    EXPECT_EQ(command(1, 90.0, 60.0, 1), 1);
    EXPECT_EQ(command(7, 0.0, 0.0, 2), 1);
    EXPECT_EQ(command(6, 0.0, 0.0, 3), 1);
    EXPECT_EQ(command(8, 0.0, 0.0, 4, 1), 1);
    EXPECT_EQ(command(1, std::nan(""), 60.0, 5), 5);
    EXPECT_EQ(command(4, 0.0, 0.0, 6), 0);
    EXPECT_EQ(command(9, 0.0, 0.0, 7, 0, 42), 0);
    std::uint16_t latch[2] = {};
    ASSERT_EQ(read(17, 2, latch), 2);
    EXPECT_EQ(latch[1], 42);
    EXPECT_EQ(station_.truth().moves, 0U);
    station_.set_remote(true);
    EXPECT_EQ(status(), 1 + 4 + 32);
}

// Result 5 for parameters no state makes acceptable, 4 for an unknown code; nothing moves.
TEST_F(ModbusTcp, BadParametersAnswerBadRequest) {
    EXPECT_EQ(command(1, std::nan(""), 60.0, 1), 5);  // target not finite
    EXPECT_EQ(command(1, 10.0, -60.0, 2), 5);         // negative rate
    EXPECT_EQ(command(2, 10.0, 0.0, 3), 5);           // rate 0
    EXPECT_EQ(command(2, 10.0, std::nan(""), 4), 5);  // rate not finite
    EXPECT_EQ(command(3, 0.0, -301.0, 5), 5);         // spin beyond 300 °/s
    EXPECT_EQ(command(8, 0.0, 0.0, 6, 7), 5);         // pointing 7 is none of 0…4
    EXPECT_EQ(command(12, 0.0, 0.0, 7), 4);           // no command 12
    EXPECT_EQ(station_.truth().moves, 0U);
    EXPECT_EQ(status(), 1 + 4 + 32);
}

// position_deg is unwrapped; position_mdeg goes on modulo 2³² past +2147483.647°.
// 2147484° = 2147484000 m° = 2³¹ + 352 = 0x80000160: as int32, −2147483296 m°.
// The move: 2.5 s ramps each way (750° together) and (2147484 − 750)/300 s = 7155.8 s.
TEST_F(ModbusTcp, MillidegreesWrapPastTheInt32RangeWhilePositionDegGoesOn) {
    // The first read after the 2 h of virtual time integrates the gyro through them: give the
    // server more than the fixture's 300 ms on a loaded machine.
    modbus_set_response_timeout(client_, 10, 0);
    ASSERT_EQ(command(1, 2147484.0, 300.0, 1), 0);
    clock_.sleep_for(7200s);
    EXPECT_EQ(status(), 1 + 4 + 32);
    EXPECT_EQ(float64_at(2), 2147484.0);
    std::uint16_t mdeg[2] = {};
    ASSERT_EQ(read(35, 2, mdeg), 2);
    EXPECT_EQ(mdeg[0], 0x8000);
    EXPECT_EQ(mdeg[1], 0x0160);
    // move_to 0 travels the signed difference: back all the way, not to the nearest 360°.
    ASSERT_EQ(command(1, 0.0, 300.0, 2), 0);
    clock_.sleep_for(1s);
    EXPECT_LT(float64_at(6), 0.0);  // rate_deg_s: turning back
}

// time_s: seconds since the controller's power-on (the station's start), not reset by a zero.
TEST_F(ModbusTcp, TimeCountsFromPowerOnAndAZeroLeavesIt) {
    EXPECT_EQ(float64_at(27), 0.0);
    clock_.sleep_for(2500ms);
    EXPECT_EQ(float64_at(27), 2.5);
    ASSERT_EQ(command(7, 0.0, 0.0, 1), 0);
    EXPECT_EQ(float64_at(27), 2.5);
    clock_.sleep_for(500ms);
    EXPECT_EQ(float64_at(27), 3.0);
}

// The e-stop latches: bits 3 (8) and 4 (16) and fault_code 2 outlive the button; clear fault
// answers 2 while it is pressed, 1 while the table brakes (60 °/s at 1200 °/s²: 0.05 s), 0
// once released and at rest.
TEST_F(ModbusTcp, EstopReleaseIsSeenByClearFault) {
    ASSERT_EQ(command(1, 90.0, 60.0, 1), 0);
    clock_.sleep_for(1s);
    station_.press_estop();
    EXPECT_EQ(status(), 2 + 8 + 16 + 32);
    EXPECT_EQ(command(6, 0.0, 0.0, 2), 2);
    station_.release_estop();
    EXPECT_EQ(status(), 2 + 8 + 16 + 32);  // the release alone shows nothing
    EXPECT_EQ(command(6, 0.0, 0.0, 3), 1);
    clock_.sleep_for(1s);
    EXPECT_EQ(status(), 8 + 16 + 32);
    EXPECT_EQ(command(6, 0.0, 0.0, 4), 0);
    EXPECT_EQ(status(), 1 + 32);  // the move was cut short: not in position
    std::uint16_t code = 0xFFFF;
    ASSERT_EQ(read(1, 1, &code), 1);
    EXPECT_EQ(code, 0);
}

// A write leaving cmd_seq ≠ command_ack runs the block as it stands; 0 is a value like any.
TEST_F(ModbusTcp, ALoneWriteOfANewCmdSeqRepeatsTheLastCommand) {
    ASSERT_EQ(command(2, 10.0, 60.0, 1), 0);  // move_by 10
    clock_.sleep_for(1s);
    ASSERT_EQ(modbus_write_register(client_, 110, 2), 1);  // cmd_seq alone, new
    EXPECT_EQ(station_.truth().moves, 2U);
    clock_.sleep_for(1s);
    EXPECT_NEAR(float64_at(10), 20.0, 1e-9);
    EXPECT_NEAR(float64_at(2), 20.0, 1e-9);
    ASSERT_EQ(modbus_write_register(client_, 110, 2), 1);  // = command_ack: nothing
    EXPECT_EQ(station_.truth().moves, 2U);
    // Parameters alone (45°) run nothing; the next new cmd_seq runs them.
    std::uint16_t target[4] = {};
    be_words(45.0, target);
    ASSERT_EQ(modbus_write_registers(client_, 100, 4, target), 4);
    EXPECT_EQ(station_.truth().moves, 2U);
    ASSERT_EQ(modbus_write_register(client_, 110, 0), 1);  // 0 ≠ command_ack 2: new
    EXPECT_EQ(station_.truth().moves, 3U);
    EXPECT_NEAR(float64_at(10), 65.0, 1e-9);
    std::uint16_t ack = 0xFFFF;
    ASSERT_EQ(read(16, 1, &ack), 1);
    EXPECT_EQ(ack, 0);
}

// Reads inside 0…227 (the latch FIFO's ten entries of 11 registers from 118; gaps read 0);
// past it exception 02; more than 125 registers 03; writes
// to rw registers only, else 02 and nothing changes; functions other than 03, 06 and 16: 01.
// TCP answers any unit id.
TEST_F(ModbusTcp, AddressesFunctionsAndUnitIds) {
    std::array<std::uint16_t, 63> gap{};
    gap.fill(0xFFFF);
    ASSERT_EQ(read(37, 63, gap.data()), 63);
    for (const std::uint16_t v : gap) {
        EXPECT_EQ(v, 0);
    }
    std::uint16_t r[4] = {};
    EXPECT_EQ(read(226, 4, r), -1);  // 226…229: 228 is past the FIFO's last entry
    EXPECT_EQ(errno, EMBXILADD);
    EXPECT_EQ(read(109, 4, r), 4);
    ASSERT_EQ(read(113, 1, r), 1);
    EXPECT_EQ(r[0], 10);                                    // latch_fifo_depth
    EXPECT_EQ(modbus_write_register(client_, 113, 1), -1);  // the FIFO is read-only
    EXPECT_EQ(errno, EMBXILADD);
    EXPECT_EQ(modbus_write_register(client_, 50, 1), -1);
    EXPECT_EQ(errno, EMBXILADD);
    const std::uint16_t two[2] = {0x4024, 0};  // 99 (a gap) and 100
    EXPECT_EQ(modbus_write_registers(client_, 99, 2, two), -1);
    EXPECT_EQ(errno, EMBXILADD);
    ASSERT_EQ(read(100, 1, r), 1);
    EXPECT_EQ(r[0], 0);  // the refused write changed nothing
    EXPECT_EQ(modbus_read_input_registers(client_, 0, 1, r), -1);
    EXPECT_EQ(errno, EMBXILFUN);
    std::uint8_t coil = 0;
    EXPECT_EQ(modbus_read_bits(client_, 0, 1, &coil), -1);
    EXPECT_EQ(errno, EMBXILFUN);
    // 126 registers, sent raw (the client library refuses to ask): exception 0x83, code 03.
    const std::uint8_t too_many[] = {1, 0x03, 0, 0, 0, 126};
    ASSERT_GT(modbus_send_raw_request(client_, too_many, sizeof too_many), 0);
    std::uint8_t rsp[MODBUS_TCP_MAX_ADU_LENGTH] = {};
    ASSERT_EQ(modbus_receive_confirmation(client_, rsp), 9)  // MBAP 7 + function + code
        << modbus_strerror(errno);
    EXPECT_EQ(rsp[7], 0x83);
    EXPECT_EQ(rsp[8], 0x03);
    modbus_set_slave(client_, 9);
    EXPECT_EQ(read(0, 1, r), 1);
    EXPECT_EQ(r[0], 1 + 4 + 32);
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

// RTU unit 0 is a broadcast: a write runs and is not answered, a read is ignored.
TEST_F(ModbusRtu, BroadcastWritesRunUnanswered) {
    modbus_set_slave(client_, 0);
    auto block = move_90_at_60(1);
    (void)modbus_write_registers(client_, 100, 11, block.data());  // no reply to wait for
    const auto deadline = std::chrono::steady_clock::now() + 1s;
    while (station_.truth().moves == 0 && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(5ms);
    }
    EXPECT_EQ(station_.truth().moves, 1U);
    std::uint16_t status = 0;
    EXPECT_EQ(modbus_read_registers(client_, 0, 1, &status), -1);
    modbus_flush(client_);
    modbus_set_slave(client_, 1);
    std::uint16_t ack = 0;
    ASSERT_EQ(modbus_read_registers(client_, 16, 1, &ack), 1) << modbus_strerror(errno);
    EXPECT_EQ(ack, 1);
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
