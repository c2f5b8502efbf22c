// The turntable's ASCII line protocol on a pty, spoken byte by byte by the test.

#include "gyrocal/sim/line_turntable_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "quiet_params.hpp"
#include "raw_io.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;

// NMEA-style checksum, written here independently of the project's codec.
std::string framed(const std::string& payload) {
    unsigned x = 0;
    for (const char ch : payload) {
        const auto c = static_cast<unsigned char>(ch);
        x ^= c;
    }
    char tail[8];
    std::snprintf(tail, sizeof tail, "*%02X\r\n", x);
    return payload + tail;
}

class LineServer : public ::testing::Test {
  protected:
    void SetUp() override {
        server_.start();
        tty_ = gyrocal::test::RawFd::open_tty(server_.endpoint());
        ASSERT_GE(tty_.get(), 0);
    }
    void TearDown() override { server_.stop(); }
    std::string ask(const std::string& payload) {
        tty_.write_all(framed(payload));
        return tty_.read_line(1000);
    }

    VirtualClock clock_;
    SimStation station_{test::quiet_params(), clock_};
    LinkFaults faults_;
    LineTurntableServer server_{station_, faults_};
    gyrocal::test::RawFd tty_;
};

TEST_F(LineServer, IdentifiesItselfWithAChecksummedLine) {
    // 'I' 0x49 ^ 'D' 0x44 ^ 'N' 0x4E ^ '?' 0x3F = 0x7C.
    EXPECT_EQ(framed("IDN?"), "IDN?*7C\r\n");
    EXPECT_EQ(ask("IDN?"), framed("IDN gyrocal-sim turntable"));
}

TEST_F(LineServer, MovesAndReportsPosition) {
    EXPECT_EQ(ask("MOV 90 60"), framed("OK MOV"));
    clock_.sleep_for(2s);  // 0.5 + 1 + 0.5 s at 120 °/s²
    const std::string pos = ask("POS?");
    // "POS 90.000000000 0.000000 0025 2.000000": status 0x25 = ready | in position | remote.
    EXPECT_EQ(pos, framed("POS 90.000000000 0.000000 0025 2.000000"));
}

TEST_F(LineServer, RefusalsAreErrorLines) {
    EXPECT_EQ(ask("FLY"), framed("ERR 4 unknown command 'FLY'"));
    EXPECT_EQ(ask("MOV ninety 60"), framed("ERR 5 expected two numbers"));
    // docs/protocols.md: 5 for a parameter no state makes acceptable, as Modbus command_result 5.
    EXPECT_EQ(ask("MOV 90 400"), framed("ERR 5 rate 400 deg/s outside (0, 300]"));
    EXPECT_EQ(ask("MOV 90 -60"), framed("ERR 5 rate -60 deg/s outside (0, 300]"));
    EXPECT_EQ(ask("MOV nan 60"), framed("ERR 5 expected two numbers"));
    EXPECT_EQ(ask("SPN 400"), framed("ERR 5 spin rate outside the table's limits"));
    EXPECT_EQ(ask("PNT sideways"), framed("ERR 5 unknown pointing 'sideways'"));
    EXPECT_EQ(ask("STP now"), framed("ERR 5 STP takes 0 arguments"));
    EXPECT_EQ(ask("MOV 90"), framed("ERR 5 MOV takes 2 arguments"));
    EXPECT_EQ(station_.truth().moves, 0U);
    // 1 for a state: a move while one runs.
    EXPECT_EQ(ask("MOV 90 60"), framed("OK MOV"));
    EXPECT_EQ(ask("MOV 10 60"), framed("ERR 1 table is moving"));
}

// docs/protocols.md: a line whose checksum does not match is discarded, neither acted on nor
// answered; the next good request is answered as usual.
TEST_F(LineServer, BadChecksumIsDiscardedUnanswered) {
    tty_.write_all(std::string{"MOV 90 60*00\r\n"});  // the right checksum is 0x5B
    EXPECT_EQ(tty_.read_line(300), "");
    EXPECT_EQ(station_.truth().moves, 0U);
    tty_.write_all(std::string{"no checksum at all\r\n"});
    EXPECT_EQ(tty_.read_line(300), "");
    EXPECT_EQ(ask("IDN?"), framed("IDN gyrocal-sim turntable"));
}

// <status_hex>: four uppercase hex digits of the Modbus status word; STA names the pointing.
TEST_F(LineServer, StatusWordAndPointingByName) {
    EXPECT_EQ(ask("STA?"), framed("STA 0025 0 up"));  // 0x01 ready | 0x04 in position | 0x20
    EXPECT_EQ(ask("PNT north"), framed("OK PNT"));
    // 0x40 re-pointing | 0x20 remote; the pointing is up until it ends (20 s).
    EXPECT_EQ(ask("STA?"), framed("STA 0060 0 up"));
    clock_.sleep_for(21s);
    EXPECT_EQ(ask("STA?"), framed("STA 0025 0 north"));
}

// Under the local panel every request but STP, EST, TRG and the queries answers ERR 1; a bad
// parameter is still ERR 5 (parameters first). Status: 0x04 in position only.
TEST_F(LineServer, LocalPanelRefusesAllButStopEstopAndLatch) {
    station_.set_remote(false);
    EXPECT_EQ(ask("STA?"), framed("STA 0004 0 up"));
    const std::string local = "table under local control (remote is off)";
    EXPECT_EQ(ask("MOV 10 10"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("MVR 10 10"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("SPN 10"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("ZER"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("CLR"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("PNT north"), framed("ERR 1 " + local));
    EXPECT_EQ(ask("MOV 10 0"), framed("ERR 5 rate 0 deg/s outside (0, 300]"));
    EXPECT_EQ(ask("STP"), framed("OK STP"));
    EXPECT_EQ(ask("TRG 3"), framed("OK TRG 3"));
    EXPECT_EQ(ask("LAT?"), framed("LAT 3 0.000000000 0.000000"));
    EXPECT_EQ(ask("EST"), framed("OK EST"));
    EXPECT_EQ(ask("STA?"), framed("STA 001C 2 up"));  // 0x04 | 0x08 fault | 0x10 e-stop
}

// TRG latches the table. Coupled (the fixture's default), it fires the one trigger line, so
// the DAQ latches too; decoupled, only the table latches.
TEST_F(LineServer, TriggerFiresTheDaqOnlyWhenCoupled) {
    const int port = station_.open_daq_port();
    EXPECT_EQ(ask("TRG 8"), framed("OK TRG 8"));
    const auto samples = station_.daq_drain(port);
    ASSERT_EQ(samples.size(), 1U);
    EXPECT_EQ(samples[0].trigger_id, 8U);
}

TEST(LineServerDecoupled, TriggerLatchesTheTableOnly) {
    VirtualClock clock;
    SimParams p = test::quiet_params();
    p.coupled_trigger = false;
    SimStation station{p, clock};
    LinkFaults faults;
    LineTurntableServer server{station, faults};
    server.start();
    const int port = station.open_daq_port();
    auto tty = gyrocal::test::RawFd::open_tty(server.endpoint());
    ASSERT_GE(tty.get(), 0);
    tty.write_all(framed("TRG 8"));
    EXPECT_EQ(tty.read_line(1000), framed("OK TRG 8"));
    tty.write_all(framed("LAT?"));
    EXPECT_EQ(tty.read_line(1000), framed("LAT 8 0.000000000 0.000000"));
    EXPECT_TRUE(station.daq_drain(port).empty());
    server.stop();
}

TEST_F(LineServer, TriggerLatchesThePosition) {
    EXPECT_EQ(ask("MOV 360 60"), framed("OK MOV"));
    clock_.sleep_for(3s);  // 15° + 60·2.5 = 165°
    EXPECT_EQ(ask("TRG 42"), framed("OK TRG 42"));
    EXPECT_EQ(ask("LAT?"), framed("LAT 42 165.000000000 3.000000"));
}

TEST_F(LineServer, EstopThenClear) {
    EXPECT_EQ(ask("EST"), framed("OK EST"));
    // 0x001C: in position (4) | fault (8) | e-stop (16); remote (32) → 0x003C; code 2.
    EXPECT_EQ(ask("STA?"), framed("STA 003C 2 up"));
    EXPECT_EQ(ask("MOV 10 10"), framed("ERR 2 emergency stop latched: clear it first"));
    EXPECT_EQ(ask("CLR"), framed("OK CLR"));
    EXPECT_EQ(ask("MOV 10 10"), framed("OK MOV"));
}

TEST_F(LineServer, GarbageBeforeAReply) {
    faults_.garbage_replies = 1;
    tty_.write_all(framed("IDN?"));
    const std::string first = tty_.read_line(1000);
    const std::string second = tty_.read_line(1000);
    // The noise burst ends in its own "\r\n" and carries no valid checksum; the reply follows.
    EXPECT_EQ(first.find('*'), std::string::npos);
    EXPECT_EQ(second, framed("IDN gyrocal-sim turntable"));
}

TEST_F(LineServer, CorruptChecksumAndDroppedReply) {
    faults_.corrupt_replies = 1;
    const std::string bad = ask("IDN?");
    EXPECT_NE(bad, framed("IDN gyrocal-sim turntable"));
    EXPECT_EQ(bad.substr(0, 26), "IDN gyrocal-sim turntable*");
    faults_.drop_replies = 1;
    tty_.write_all(framed("IDN?"));
    EXPECT_EQ(tty_.read_line(200), "");
    EXPECT_EQ(ask("IDN?"), framed("IDN gyrocal-sim turntable"));
}

TEST_F(LineServer, HangUpEndsTheLink) {
    faults_.close_next = 1;
    tty_.write_all(framed("IDN?"));
    // The master is gone: the slave reads end of file (or EIO) at once.
    std::uint8_t c = 0;
    const ssize_t n = ::read(tty_.get(), &c, 1);
    EXPECT_LE(n, 0);
}

}  // namespace
}  // namespace gyrocal::sim
