// socketcan-gyro against a DAQ that streams unasked (issue 24.4, docs/protocols.md "Gyro DAQ
// on CAN": stream stop at connect, continuous draining): the simulator's DAQ streams at
// 1000 Hz before the driver connects, and a 1000 Hz stream runs while nobody takes its
// samples. Quiet parameters: K = 2768 counts/°, no noise, so a latched sample at θ after a
// zero counts ⌊2768·θ⌋ (30°: 83040).

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <chrono>
#include <memory>
#include <thread>

#include "gyrocal/drivers/can/socketcan_gyro.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "quiet_params.hpp"
#include "raw_io.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

class CanGyroStream : public ::testing::Test {
  protected:
    // The DAQ (port 0, the only one) streams at `unasked_hz` from before the connect, for
    // 1 s of station time in 10 ms steps, before the driver connects.
    void start(double unasked_hz) {
        station_ = std::make_unique<sim::SimStation>(sim::test::quiet_params(), clock_);
        int fd = -1;
        server_ = sim::CanGyroServer::socketpair(*station_, faults_, {}, &fd);
        bus_ = gyrocal::test::RawFd(fd);
        server_->start();
        if (unasked_hz > 0.0) {
            station_->daq_stream(0, unasked_hz);
            advance(1s);
        }
        gyro_ = std::make_unique<SocketCanGyro>("gyro", clock_, CanGyroOptions{},
                                                socketpair_carrier_factory(bus_.get()));
        ASSERT_TRUE(gyro_->connect().ok());
        ASSERT_TRUE(gyro_->activate().ok());
    }
    void TearDown() override {
        gyro_.reset();
        if (server_) {
            server_->stop();
        }
    }
    // Station time in 10 ms steps at the pace of real time, as a DAQ streams (a socket's
    // queue holds about 280 frames, 140 ms at 1000 Hz): nobody calls the driver meanwhile.
    void advance(std::chrono::milliseconds d) {
        for (auto t = 0ms; t < d; t += 10ms) {
            clock_.sleep_for(10ms);
            std::this_thread::sleep_for(10ms);
        }
    }
    GyroSample latched(std::uint32_t trigger) {
        EXPECT_TRUE(gyro_->software_trigger(trigger).ok());
        auto s = gyro_->read_latched(trigger, 1s);
        EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
        return s.ok() ? s.value() : GyroSample{};
    }

    VirtualClock clock_;
    sim::LinkFaults faults_;
    std::unique_ptr<sim::SimStation> station_;
    std::unique_ptr<sim::CanGyroServer> server_;
    gyrocal::test::RawFd bus_;
    std::unique_ptr<SocketCanGyro> gyro_;
};

TEST_F(CanGyroStream, AnUnaskedStreamIsStoppedAtConnect) {
    start(1000.0);
    const GyroSample a = latched(1);
    advance(1s);
    const GyroSample b = latched(2);
    // One sequence number runs through latched and streamed samples alike: had the DAQ gone
    // on streaming, 1000 samples would lie between the two latches.
    EXPECT_EQ(b.sequence, a.sequence + 1);
    EXPECT_EQ(b.lost_before, 0U);
    auto streamed = gyro_->take_samples();
    ASSERT_TRUE(streamed.ok());
    EXPECT_TRUE(streamed.value().empty());
    // The count survives it: a zero, a 30° move (1 s at 60 °/s with 120 °/s²), a latch.
    ASSERT_TRUE(gyro_->zero().ok());
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    advance(2s);
    EXPECT_EQ(latched(3).counts, 83040);
}

TEST_F(CanGyroStream, AThousandHertzStreamIsDrainedWhileNobodyAsks) {
    start(0.0);
    ASSERT_TRUE(gyro_->zero().ok());
    ASSERT_TRUE(gyro_->start_stream(1000.0).ok());
    // 3 s of station time: 3000 samples, 6000 frames, twenty times what a socket queue holds
    // unread; the driver's own thread reads them as they come.
    advance(3000ms);
    auto streamed = gyro_->take_samples();
    ASSERT_TRUE(streamed.ok());
    const auto& v = streamed.value();
    // 1000 Hz for 3 s: 3000 ticks, give or take the one at either end.
    EXPECT_GE(v.size(), 2999U);
    EXPECT_LE(v.size(), 3001U);
    for (std::size_t i = 1; i < v.size(); ++i) {
        ASSERT_EQ(v[i].sequence, v[i - 1].sequence + 1) << "sample " << i;
        ASSERT_EQ(v[i].lost_before, 0U) << "sample " << i;
    }
    EXPECT_EQ(gyro_->stats().frames_lost, 0U);
    // A latched sample in the stream: its count is exact after a 30° move.
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    advance(2s);
    EXPECT_EQ(latched(4).counts, 83040);
    ASSERT_TRUE(gyro_->stop_stream().ok());
}

}  // namespace
}  // namespace gyrocal::drivers
