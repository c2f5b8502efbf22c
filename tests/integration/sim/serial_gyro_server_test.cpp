// The gyro DAQ's framed serial protocol on a pty, with frames built and parsed by hand.

#include "gyrocal/sim/serial_gyro_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <utility>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "quiet_params.hpp"
#include "raw_io.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

// CRC-16/CCITT-FALSE, bit by bit, independent of the project's table or loop.
std::uint16_t crc_ccitt(const Bytes& b) {
    // unsigned, not uint16_t: a uint16_t is promoted to int by <<, and with UBSan's shift checks
    // GCC no longer sees that the int is non-negative and warns (-Wsign-conversion).
    unsigned crc = 0xFFFFU;
    for (std::uint8_t byte : b) {
        crc ^= unsigned{byte} << 8U;
        for (int i = 0; i < 8; ++i) {
            crc = ((crc & 0x8000U) ? (crc << 1U) ^ 0x1021U : crc << 1U) & 0xFFFFU;
        }
    }
    return static_cast<std::uint16_t>(crc);
}

Bytes frame(std::uint8_t type, Bytes payload) {
    Bytes body{type, static_cast<std::uint8_t>(payload.size())};
    body.insert(body.end(), payload.begin(), payload.end());
    const std::uint16_t crc = crc_ccitt(body);
    Bytes out{0xA5, 0x5A};
    out.insert(out.end(), body.begin(), body.end());
    out.push_back(static_cast<std::uint8_t>(crc & 0xFF));
    out.push_back(static_cast<std::uint8_t>(crc >> 8));
    return out;
}

struct Sample {
    std::uint32_t counter;
    std::uint16_t sequence;
    std::uint8_t status;
    std::uint16_t trigger;
    std::int64_t angle_ndeg;
};

// Splits a byte stream into frames of the given type (no resynchronisation: the test expects
// a clean stream) and decodes samples by hand.
std::vector<Bytes> frames_of(const Bytes& s) {
    std::vector<Bytes> out;
    for (std::size_t i = 0; i + 6 <= s.size();) {
        if (s[i] != 0xA5 || s[i + 1] != 0x5A) {
            ++i;
            continue;
        }
        const std::size_t len = s[i + 3];
        if (i + 6 + len > s.size()) {
            break;
        }
        out.emplace_back(s.begin() + static_cast<long>(i),
                         s.begin() + static_cast<long>(i + 6 + len));
        i += 6 + len;
    }
    return out;
}

Sample sample_of(const Bytes& f) {
    Sample s{};
    const std::uint8_t* p = f.data() + 4;
    s.counter = static_cast<std::uint32_t>(p[0] | (p[1] << 8) | (p[2] << 16) |
                                           (static_cast<std::uint32_t>(p[3]) << 24));
    s.sequence = static_cast<std::uint16_t>(p[4] | (p[5] << 8));
    s.status = p[6];
    s.trigger = static_cast<std::uint16_t>(p[7] | (p[8] << 8));
    std::uint64_t a = 0;
    for (int i = 7; i >= 0; --i) {
        a = (a << 8U) | p[9 + i];
    }
    std::memcpy(&s.angle_ndeg, &a, sizeof a);
    return s;
}

class SerialGyro : public ::testing::Test {
  protected:
    void SetUp() override {
        server_.start();
        tty_ = gyrocal::test::RawFd::open_tty(server_.endpoint());
        ASSERT_GE(tty_.get(), 0);
    }
    void TearDown() override { server_.stop(); }

    VirtualClock clock_;
    SimStation station_{test::quiet_params(), clock_};
    LinkFaults faults_;
    SerialGyroServer server_{station_, faults_};
    gyrocal::test::RawFd tty_;
};

TEST_F(SerialGyro, ZeroIsAcknowledged) {
    tty_.write_all(frame(0x10, {}));
    const Bytes reply = tty_.read_for(1000, 8);
    // Ack: type 0x20, len 2, payload {0x10 acknowledged, 0 ok}.
    EXPECT_EQ(reply, frame(0x20, {0x10, 0x00}));
}

TEST_F(SerialGyro, TriggerGivesALatchedSampleOfTheTableAngle) {
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    // 30° at K = 2768 counts/° (quiet: no scale error) = 83040 counts, angle 30e9 n°.
    tty_.write_all(frame(0x11, {0x07, 0x00}));  // trigger id 7
    const auto fs = frames_of(tty_.read_for(1000, 8 + 23));
    ASSERT_EQ(fs.size(), 2U);
    EXPECT_EQ(fs[0], frame(0x20, {0x11, 0x00}));
    ASSERT_EQ(fs[1][2], 0x01);
    ASSERT_EQ(fs[1][3], 17);
    const Sample s = sample_of(fs[1]);
    EXPECT_EQ(s.counter, 83040U);
    EXPECT_EQ(s.status, 0x01);  // latched
    EXPECT_EQ(s.trigger, 7);
    EXPECT_EQ(s.angle_ndeg, 30'000'000'000LL);
}

TEST_F(SerialGyro, StreamsAtTheRequestedRateWithSequenceNumbers) {
    tty_.write_all(frame(0x12, {0xC8, 0x00}));  // 200 Hz
    ASSERT_EQ(tty_.read_for(1000, 8), frame(0x20, {0x12, 0x00}));
    clock_.sleep_for(100ms);  // 20 samples at 200 Hz
    const auto fs = frames_of(tty_.read_for(1000, 20 * 23));
    ASSERT_EQ(fs.size(), 20U);
    for (std::size_t i = 0; i < fs.size(); ++i) {
        const Sample s = sample_of(fs[i]);
        EXPECT_EQ(s.sequence, i);
        EXPECT_EQ(s.status, 0x02);  // streaming
    }
}

TEST_F(SerialGyro, LostSamplesLeaveAGapInTheSequence) {
    tty_.write_all(frame(0x12, {0xC8, 0x00}));
    ASSERT_EQ(tty_.read_for(1000, 8).size(), 8U);
    faults_.lose_frames = 3;
    clock_.sleep_for(50ms);  // samples 0…9, of which 0, 1, 2 are lost
    const auto fs = frames_of(tty_.read_for(1000, 7 * 23));
    ASSERT_EQ(fs.size(), 7U);
    EXPECT_EQ(sample_of(fs[0]).sequence, 3);
}

TEST_F(SerialGyro, CorruptCrcAndGarbage) {
    faults_.corrupt_replies = 1;
    faults_.garbage_replies = 1;
    tty_.write_all(frame(0x10, {}));
    const Bytes got = tty_.read_for(300);
    const Bytes good = frame(0x20, {0x10, 0x00});
    ASSERT_GT(got.size(), good.size());  // noise first
    const Bytes tail(got.end() - static_cast<long>(good.size()), got.end());
    EXPECT_NE(tail, good);                                                // the CRC is broken
    EXPECT_TRUE(std::equal(good.begin(), good.end() - 1, tail.begin()));  // only the CRC
}

// docs/protocols.md "Protocols": every frame is acknowledged, 0 ok, 1 unknown type, 2 bad argument
// (a payload length wrong for the type, rate 0).
TEST_F(SerialGyro, AckResultCodes) {
    const std::pair<Bytes, Bytes> cases[] = {
        {frame(0x42, {}), frame(0x20, {0x42, 0x01})},            // no such type
        {frame(0x10, {0x01}), frame(0x20, {0x10, 0x02})},        // zero with a payload
        {frame(0x11, {0x07}), frame(0x20, {0x11, 0x02})},        // trigger id of one byte
        {frame(0x12, {0x00, 0x00}), frame(0x20, {0x12, 0x02})},  // rate 0
        {frame(0x13, {0x00}), frame(0x20, {0x13, 0x02})},        // stream stop with a payload
        {frame(0x13, {}), frame(0x20, {0x13, 0x00})},
    };
    for (const auto& [request, ack] : cases) {
        tty_.write_all(request);
        EXPECT_EQ(tty_.read_for(1000, 8), ack);
    }
}

// A frame whose CRC does not match is discarded unanswered; the next good one is answered.
TEST_F(SerialGyro, BadCrcIsDiscardedUnanswered) {
    Bytes bad = frame(0x11, {0x07, 0x00});
    bad.back() ^= 0x01U;
    const int port = station_.open_daq_port();
    tty_.write_all(bad);
    EXPECT_TRUE(tty_.read_for(300).empty());
    EXPECT_TRUE(station_.daq_drain(port).empty());  // the trigger was not acted on
    tty_.write_all(frame(0x10, {}));
    EXPECT_EQ(tty_.read_for(1000, 8), frame(0x20, {0x10, 0x00}));
}

// The instrument's warm-up (0x04) and fault (0x80) bits ride on the latched sample's 0x01.
TEST_F(SerialGyro, SamplesCarryTheWarmupAndFaultBits) {
    station_.add_gyro_status({protocol::kStatusWarmup | protocol::kStatusFault, 0.0, 10.0});
    tty_.write_all(frame(0x11, {0x04, 0x00}));
    const auto fs = frames_of(tty_.read_for(1000, 8 + 23));
    ASSERT_EQ(fs.size(), 2U);
    EXPECT_EQ(fs[0], frame(0x20, {0x11, 0x00}));  // the ack first
    EXPECT_EQ(sample_of(fs[1]).status, 0x01 | 0x04 | 0x80);
}

// A zero sets the angle to 0 and leaves the counter: 30° is 83040 counts before and after.
TEST_F(SerialGyro, ZeroResetsTheAngleNotTheCounter) {
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    tty_.write_all(frame(0x10, {}));
    ASSERT_EQ(tty_.read_for(1000, 8), frame(0x20, {0x10, 0x00}));
    tty_.write_all(frame(0x11, {0x05, 0x00}));
    const auto fs = frames_of(tty_.read_for(1000, 8 + 23));
    ASSERT_EQ(fs.size(), 2U);
    const Sample s = sample_of(fs[1]);
    EXPECT_EQ(s.counter, 83040U);
    EXPECT_EQ(s.angle_ndeg, 0);
}

}  // namespace
}  // namespace gyrocal::sim
