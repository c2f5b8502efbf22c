// The gyro DAQ on the socket carriers of struct can_frame bytes, parsed by hand.

#include "gyrocal/sim/can_gyro_server.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <sys/socket.h>
#include <sys/un.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <utility>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "quiet_params.hpp"
#include "raw_io.hpp"
#include "temp_file.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;

can_frame make(std::uint32_t id, std::initializer_list<std::uint8_t> data) {
    can_frame f{};
    f.can_id = id;
    f.len = static_cast<std::uint8_t>(data.size());
    std::copy(data.begin(), data.end(), f.data);
    return f;
}

std::vector<can_frame> frames_in(const gyrocal::test::RawFd& fd, int ms, std::size_t want) {
    std::vector<can_frame> out;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (out.size() < want && std::chrono::steady_clock::now() < deadline) {
        pollfd p{fd.get(), POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) {
            continue;
        }
        can_frame f{};
        if (::recv(fd.get(), &f, sizeof f, 0) == static_cast<ssize_t>(sizeof f)) {
            out.push_back(f);
        }
    }
    return out;
}

std::vector<can_frame> only(const std::vector<can_frame>& fs, std::uint32_t id) {
    std::vector<can_frame> out;
    for (const auto& f : fs) {
        if (f.can_id == id) {
            out.push_back(f);
        }
    }
    return out;
}

std::uint32_t counter_of(const can_frame& a) {
    return static_cast<std::uint32_t>(a.data[0] | (a.data[1] << 8) | (a.data[2] << 16) |
                                      (static_cast<std::uint32_t>(a.data[3]) << 24));
}

std::int64_t angle_of(const can_frame& b) {
    std::uint64_t v = 0;
    for (int i = 6; i >= 0; --i) {
        v = (v << 8U) | b.data[i];
    }
    if (v & (1ULL << 55U)) {
        v |= 0xFF00000000000000ULL;  // sign-extend 56 bits
    }
    std::int64_t s = 0;
    std::memcpy(&s, &v, sizeof s);
    return s;
}

class CanGyro : public ::testing::Test {
  protected:
    void SetUp() override {
        int fd = -1;
        server_ = CanGyroServer::socketpair(station_, faults_, protocol::GyroCanLayout{}, &fd);
        bus_ = gyrocal::test::RawFd(fd);
        server_->start();
    }
    void TearDown() override { server_->stop(); }
    void send(const can_frame& f) { ASSERT_EQ(::send(bus_.get(), &f, sizeof f, 0), 16); }

    VirtualClock clock_;
    SimStation station_{test::quiet_params(), clock_};
    LinkFaults faults_;
    std::unique_ptr<CanGyroServer> server_;
    gyrocal::test::RawFd bus_;
};

TEST_F(CanGyro, SyncLatchesASamplePair) {
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    send(make(0x080, {0x05, 0x00}));  // SYNC, trigger id 5
    const auto fs = frames_in(bus_, 1000, 3);
    const auto a = only(fs, 0x181);
    const auto b = only(fs, 0x281);
    ASSERT_EQ(a.size(), 1U);
    ASSERT_EQ(b.size(), 1U);
    // 30° · 2768 = 83040 counts; angle 30e9 n°; status latched; trigger id 5 in bytes 6–7.
    EXPECT_EQ(counter_of(a[0]), 83040U);
    EXPECT_EQ(a[0].data[5], 0x01);
    EXPECT_EQ(a[0].data[6], 5);
    EXPECT_EQ(angle_of(b[0]), 30'000'000'000LL);
    EXPECT_EQ(a[0].data[4], b[0].data[7]);  // the pair shares its sequence number
}

TEST_F(CanGyro, StreamCommandIsAnsweredAndStreams) {
    send(make(0x601, {0x02, 0xC8, 0x00}));  // stream start at 200 Hz
    const auto reply = only(frames_in(bus_, 1000, 2), 0x581);
    ASSERT_FALSE(reply.empty());
    EXPECT_EQ(reply[0].data[0], 0x02);
    EXPECT_EQ(reply[0].data[1], 0x00);
    clock_.sleep_for(100ms);  // 20 samples
    const auto a = only(frames_in(bus_, 1000, 41), 0x181);
    ASSERT_EQ(a.size(), 20U);
    for (std::size_t i = 1; i < a.size(); ++i) {
        EXPECT_EQ(static_cast<std::uint8_t>(a[i].data[4] - a[i - 1].data[4]), 1);
        EXPECT_EQ(a[i].data[5], 0x02);
    }
}

TEST_F(CanGyro, LostFramesLeaveSequenceGaps) {
    send(make(0x601, {0x02, 0xC8, 0x00}));
    (void)frames_in(bus_, 300, 2);
    faults_.lose_frames = 4;
    clock_.sleep_for(50ms);  // 10 samples, 4 lost
    const auto a = only(frames_in(bus_, 1000, 20), 0x181);
    ASSERT_EQ(a.size(), 6U);
    EXPECT_EQ(server_->samples_lost(), 4U);
}

TEST_F(CanGyro, CounterNearItsWrap) {
    station_.set_counter_near_wrap(100);
    ASSERT_TRUE(station_.move_to(1.0, 10.0).ok());  // 2768 counts: wraps after 100
    clock_.sleep_for(2s);
    send(make(0x080, {0x01, 0x00}));
    const auto a = only(frames_in(bus_, 1000, 2), 0x181);
    ASSERT_EQ(a.size(), 1U);
    EXPECT_EQ(counter_of(a[0]), 2768U - 100U);
}

TEST_F(CanGyro, BusOffErrorFrame) {
    faults_.error_frames = 1;
    // The server may have sent its first heartbeat before the fault was set: look past it.
    const auto fs = frames_in(bus_, 1000, 2);
    const auto err = std::find_if(
        fs.begin(), fs.end(), [](const can_frame& f) { return (f.can_id & CAN_ERR_FLAG) != 0; });
    ASSERT_NE(err, fs.end());
    EXPECT_NE(err->can_id & CAN_ERR_BUSOFF, 0U);
}

// docs/protocols.md "Protocols": reply [1] 0 ok, 1 unknown command, 2 bad argument; the stream rate
// is u16 little-endian: 0x64 0x00 is 100 Hz (big-endian it would be 25600 Hz).
TEST_F(CanGyro, CommandResultsAndTheStreamRateIsLittleEndian) {
    // Sends a command and returns its reply's [0] and [1] (or -1, -1 when none came).
    const auto reply_to = [&](std::initializer_list<std::uint8_t> data) {
        send(make(0x601, data));
        const auto r = only(frames_in(bus_, 300, 8), 0x581);
        return r.size() == 1 && r[0].len == 2 ? std::pair<int, int>{r[0].data[0], r[0].data[1]}
                                              : std::pair<int, int>{-1, -1};
    };
    EXPECT_EQ(reply_to({0x02, 0x64, 0x00}), (std::pair<int, int>{2, 0}));
    clock_.sleep_for(100ms);  // 10 samples at 100 Hz
    EXPECT_EQ(only(frames_in(bus_, 500, 40), 0x181).size(), 10U);
    EXPECT_EQ(reply_to({0x03}), (std::pair<int, int>{3, 0}));              // stream stop
    EXPECT_EQ(reply_to({0x02, 0x00, 0x00}), (std::pair<int, int>{2, 2}));  // rate 0
    EXPECT_EQ(reply_to({0x02, 0x64}), (std::pair<int, int>{2, 2}));        // half a rate
    EXPECT_EQ(reply_to({0x01, 0xFF}), (std::pair<int, int>{1, 2}));        // zero, a byte too many
    EXPECT_EQ(reply_to({0x09}), (std::pair<int, int>{9, 1}));              // no such command
}

// The heartbeat carries the instrument's bits (warm-up 0x04 here), as the samples do beside
// their own 0x01 latched.
TEST_F(CanGyro, HeartbeatAndSamplesCarryTheWarmupBit) {
    station_.add_gyro_status({protocol::kStatusWarmup, 0.0, 10.0});
    clock_.sleep_for(1s);  // the next heartbeat is due at 1 s (the one at 0 s may precede)
    const auto beats = only(frames_in(bus_, 500, 8), 0x701);
    ASSERT_FALSE(beats.empty());
    EXPECT_EQ(beats.back().len, 1);
    EXPECT_EQ(beats.back().data[0], 0x04);
    send(make(0x080, {0x02, 0x00}));
    const auto a = only(frames_in(bus_, 1000, 2), 0x181);
    ASSERT_EQ(a.size(), 1U);
    EXPECT_EQ(a[0].data[5], 0x01 | 0x04);
}

// A zero sets the angle to 0 and leaves the counter counting: 30° is 83040 counts either side.
TEST_F(CanGyro, ZeroResetsTheAngleNotTheCounter) {
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    send(make(0x601, {0x01}));
    const auto reply = only(frames_in(bus_, 300, 8), 0x581);
    ASSERT_EQ(reply.size(), 1U);
    EXPECT_EQ(reply[0].data[1], 0);
    send(make(0x080, {0x03, 0x00}));
    const auto fs = frames_in(bus_, 1000, 2);
    const auto a = only(fs, 0x181);
    const auto b = only(fs, 0x281);
    ASSERT_EQ(a.size(), 1U);
    ASSERT_EQ(b.size(), 1U);
    EXPECT_EQ(counter_of(a[0]), 83040U);
    EXPECT_EQ(angle_of(b[0]), 0);
}

// A 16-bit DAQ under the default layout (counter_bits: 32) sends its own 16-bit count, bytes
// 2..3 zero, and wraps at 2^16: 100 counts before the wrap is 65436 = 0xFF9C; 1° (2768
// counts) later, 2768 − 100 = 2668.
TEST(CanGyro16Bit, SendsItsOwnCountUnderA32BitLayout) {
    VirtualClock clock;
    SimParams p = test::quiet_params();
    p.gyro.counter_bits = 16;
    SimStation station(p, clock);
    LinkFaults faults;
    int fd = -1;
    auto server = CanGyroServer::socketpair(station, faults, protocol::GyroCanLayout{}, &fd);
    gyrocal::test::RawFd bus(fd);
    server->start();
    station.set_counter_near_wrap(100);
    const can_frame sync1 = make(0x080, {0x01, 0x00});
    ASSERT_EQ(::send(fd, &sync1, sizeof sync1, 0), 16);
    auto a = only(frames_in(bus, 1000, 2), 0x181);
    ASSERT_EQ(a.size(), 1U);
    EXPECT_EQ(a[0].data[0], 0x9C);
    EXPECT_EQ(a[0].data[1], 0xFF);
    EXPECT_EQ(a[0].data[2], 0x00);
    EXPECT_EQ(a[0].data[3], 0x00);
    ASSERT_TRUE(station.move_to(1.0, 10.0).ok());
    clock.sleep_for(2s);
    const can_frame sync2 = make(0x080, {0x02, 0x00});
    ASSERT_EQ(::send(fd, &sync2, sizeof sync2, 0), 16);
    a = only(frames_in(bus, 1000, 2), 0x181);
    ASSERT_EQ(a.size(), 1U);
    EXPECT_EQ(counter_of(a[0]), 2668U);
    server->stop();
}

TEST(CanGyroUnix, ClientsConnectToTheSocketPath) {
    VirtualClock clock;
    SimStation station(test::quiet_params(), clock);
    LinkFaults faults;
    gyrocal::test::TempDir dir;
    const std::string path = (dir.path() / "can0.sock").string();
    auto server = CanGyroServer::unix_socket(station, faults, protocol::GyroCanLayout{}, path);
    server->start();
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strcpy(addr.sun_path, path.c_str());
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    gyrocal::test::RawFd bus(fd);
    const can_frame sync = make(0x080, {0x09, 0x00});
    ASSERT_EQ(::send(fd, &sync, sizeof sync, 0), 16);
    const auto a = only(frames_in(bus, 1000, 3), 0x181);
    ASSERT_EQ(a.size(), 1U);
    EXPECT_EQ(a[0].data[6], 9);
    server->stop();
}

TEST(CanGyroSocketCan, WithoutAfCanTheErrorSaysSo) {
    VirtualClock clock;
    SimStation station(test::quiet_params(), clock);
    LinkFaults faults;
    const int probe = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
    if (probe >= 0) {
        ::close(probe);
        GTEST_SKIP() << "this kernel has AF_CAN; the no-AF_CAN path is not reachable here";
    }
    try {
        (void)CanGyroServer::socketcan(station, faults, protocol::GyroCanLayout{}, "vcan0");
        FAIL() << "expected an error";
    } catch (const std::system_error& e) {
        EXPECT_NE(std::string{e.what()}.find("no AF_CAN"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace gyrocal::sim
