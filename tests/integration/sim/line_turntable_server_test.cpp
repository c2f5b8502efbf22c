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
    EXPECT_EQ(ask("MOV 90 400"), framed("ERR 1 rate 400 deg/s outside (0, 300]"));
    EXPECT_EQ(ask("FLY"), framed("ERR 4 unknown command 'FLY'"));
    EXPECT_EQ(ask("MOV ninety 60"), framed("ERR 5 expected two numbers"));
    // A request with a wrong checksum is refused, not acted on.
    tty_.write_all(std::string{"MOV 90 60*00\r\n"});
    const std::string reply = tty_.read_line(1000);
    EXPECT_EQ(reply.rfind("ERR 5 ", 0), 0U) << reply;
    EXPECT_EQ(station_.truth().moves, 0U);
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
