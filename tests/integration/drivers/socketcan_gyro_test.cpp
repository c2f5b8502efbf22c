// socketcan-gyro against the simulator's CAN DAQ over the socketpair carrier, the simulator and
// the driver sharing one VirtualClock. Quiet parameters: K_true = K_nominal = 2768 counts/°,
// no noise, interpolation 64, so counts = ⌊2768·θ⌋ and angle = ⌊2768·64·θ⌋ / (2768·64).

#include "gyrocal/drivers/can/socketcan_gyro.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <chrono>
#include <memory>

#include "can_test_support.hpp"
#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "quiet_params.hpp"
#include "raw_io.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;
using test::collect;

constexpr double kK = 2768.0;  // counts per degree (quiet params)

class CanGyroDriver : public ::testing::Test {
  protected:
    void start(sim::SimParams params = sim::test::quiet_params(),
               protocol::GyroCanLayout layout = {}) {
        station_ = std::make_unique<sim::SimStation>(params, clock_);
        int fd = -1;
        server_ = sim::CanGyroServer::socketpair(*station_, faults_, layout, &fd);
        bus_ = gyrocal::test::RawFd(fd);
        server_->start();
        CanGyroOptions options;
        options.layout = layout;
        gyro_ = std::make_unique<SocketCanGyro>("gyro", clock_, options,
                                                socketpair_carrier_factory(bus_.get()));
        ASSERT_TRUE(gyro_->connect().ok());
        ASSERT_TRUE(gyro_->activate().ok());
        ASSERT_EQ(gyro_->state(), DeviceState::active);
    }
    void TearDown() override {
        gyro_.reset();
        if (server_) {
            server_->stop();
        }
    }
    GyroSample latched(std::uint32_t trigger) {
        EXPECT_TRUE(gyro_->software_trigger(trigger).ok());
        auto s = gyro_->read_latched(trigger, 1s);
        EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().describe());
        return s.ok() ? s.value() : GyroSample{};
    }
    // Streams for `chunks` × 100 ms of station time, collecting every sample: at `rate` Hz a
    // chunk holds rate/10 ticks (the clock starts 5 ms off the 10 ms grid, so no tick falls on
    // a chunk boundary).
    std::vector<GyroSample> stream_for(int chunks, double rate) {
        std::vector<GyroSample> out;
        const auto per_chunk = static_cast<std::size_t>(rate / 10.0);
        for (int c = 1; c <= chunks; ++c) {
            clock_.sleep_for(100ms);
            collect(*gyro_, out, per_chunk * static_cast<std::size_t>(c));
        }
        collect(*gyro_, out, per_chunk * static_cast<std::size_t>(chunks), 3000, true);
        return out;
    }

    VirtualClock clock_;
    sim::LinkFaults faults_;
    std::unique_ptr<sim::SimStation> station_;
    std::unique_ptr<sim::CanGyroServer> server_;
    gyrocal::test::RawFd bus_;
    std::unique_ptr<SocketCanGyro> gyro_;
};

TEST_F(CanGyroDriver, ZeroThenTriggeredSampleAt30Degrees) {
    start();
    ASSERT_TRUE(gyro_->zero().ok());
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);  // 0.5 s up to 60 °/s (15°), 0.5 s down (15°): done after 1 s
    const GyroSample s = latched(5);
    // 30° · 2768 counts/° = 83040 counts; angle ⌊2768·64·30⌋/(2768·64) = 30° exactly.
    EXPECT_EQ(s.counts, 83040);
    EXPECT_NEAR(s.angle.deg(), 30.0, 1e-9);
    ASSERT_TRUE(s.trigger.has_value());
    EXPECT_EQ(*s.trigger, 5U);
    EXPECT_EQ(s.status, GyroStatus{});  // the sim's instrument is warm and without fault
    // The sim's truth: the sensed angle since the DAQ's zero is the table's 30°.
    const sim::Truth truth = station_->truth();
    EXPECT_NEAR(truth.sensed_deg, 30.0, 1e-9);
    EXPECT_EQ(s.counts, static_cast<std::int64_t>(std::floor(kK * truth.sensed_deg + 1e-9)));
}

TEST_F(CanGyroDriver, ZeroMovesTheBaselineToTheCurrentCount) {
    start();
    ASSERT_TRUE(gyro_->zero().ok());
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    ASSERT_TRUE(gyro_->zero().ok());
    ASSERT_TRUE(station_->move_to(40.0, 60.0).ok());
    clock_.sleep_for(2s);
    const GyroSample s = latched(6);
    // ⌊2768·40⌋ − ⌊2768·30⌋ = 110720 − 83040 = 27680 counts; the angle restarted at the zero:
    // (⌊2768·64·40⌋ − ⌊2768·64·30⌋)/(2768·64) = 10°.
    EXPECT_EQ(s.counts, 27680);
    EXPECT_NEAR(s.angle.deg(), 10.0, 1e-9);
}

TEST_F(CanGyroDriver, StreamedSamplesFollowTheMove) {
    start();
    ASSERT_TRUE(gyro_->zero().ok());
    clock_.sleep_for(5ms);
    ASSERT_TRUE(gyro_->start_stream(100.0).ok());
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    const auto samples = stream_for(20, 100.0);
    // 2 s at 100 Hz: 200 samples, consecutive sequence numbers, none lost.
    ASSERT_EQ(samples.size(), 200U);
    for (std::size_t i = 1; i < samples.size(); ++i) {
        EXPECT_EQ(samples[i].sequence, samples[i - 1].sequence + 1);
        EXPECT_EQ(samples[i].lost_before, 0U);
        EXPECT_FALSE(samples[i].trigger.has_value());
        EXPECT_EQ(samples[i].status, GyroStatus{});
    }
    for (const auto& s : samples) {
        // counts = ⌊Kθ⌋ and angle·K = ⌊64Kθ⌋/64 ∈ (Kθ − 1/64, Kθ], so angle·K − counts ∈
        // (−1/64, 1).
        const double d = s.angle.deg() * kK - static_cast<double>(s.counts);
        EXPECT_GT(d, -0.016);
        EXPECT_LT(d, 1.0);
    }
    // The move ended after 1 s; the last sample (t0 + 2 s) sees all of it.
    EXPECT_EQ(samples.back().counts, 83040);
    EXPECT_NEAR(samples.back().angle.deg(), 30.0, 1e-9);
    EXPECT_EQ(gyro_->stats().frames_lost, 0U);
    ASSERT_TRUE(gyro_->stop_stream().ok());
}

TEST_F(CanGyroDriver, LostFramesAreCountedAndReported) {
    start();
    ASSERT_TRUE(gyro_->zero().ok());
    clock_.sleep_for(5ms);
    ASSERT_TRUE(gyro_->start_stream(100.0).ok());
    std::vector<GyroSample> samples;
    clock_.sleep_for(50ms);  // ticks 1..5 after t0
    collect(*gyro_, samples, 5);
    ASSERT_EQ(samples.size(), 5U);
    faults_.lose_frames = 3;  // the server drops both frames of the next 3 samples
    clock_.sleep_for(100ms);  // ticks 6..15: 10 samples, 3 dropped, 7 arrive
    collect(*gyro_, samples, 12, 3000, true);
    ASSERT_EQ(samples.size(), 12U);
    EXPECT_EQ(server_->samples_lost(), 3U);
    EXPECT_EQ(gyro_->stats().frames_lost, 3U);
    // Samples 6, 7, 8 are missing: the 6th one received follows the gap of 3.
    EXPECT_EQ(samples[5].lost_before, 3U);
    EXPECT_EQ(samples[5].sequence, samples[4].sequence + 4);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        if (i != 5) {
            EXPECT_EQ(samples[i].lost_before, 0U) << i;
        }
    }
}

TEST_F(CanGyroDriver, ThirtyTwoBitCounterWrapsWithoutAJump) {
    start();
    station_->set_counter_near_wrap(100);  // the counter register wraps 100 counts from here
    ASSERT_TRUE(gyro_->zero().ok());
    clock_.sleep_for(5ms);
    ASSERT_TRUE(gyro_->start_stream(100.0).ok());
    ASSERT_TRUE(station_->move_to(1.0, 10.0).ok());
    const auto samples = stream_for(10, 100.0);
    ASSERT_EQ(samples.size(), 100U);
    // At ≤ 10 °/s a 10 ms step is ≤ 0.1° = 276.8 counts: never a jump of 2^32.
    for (std::size_t i = 1; i < samples.size(); ++i) {
        const std::int64_t step = samples[i].counts - samples[i - 1].counts;
        EXPECT_GE(step, 0);
        EXPECT_LE(step, 277);
    }
    // Raw: 2^32 − 100 at the zero, 2768 − 100 = 2668 after the 1° move; unwrapped 2768.
    EXPECT_EQ(samples.back().counts, 2768);
    EXPECT_EQ(latched(7).counts, 2768);
}

TEST_F(CanGyroDriver, SixteenBitCounterUnwrapsThroughItsWrap) {
    sim::SimParams params = sim::test::quiet_params();
    params.gyro.counter_bits = 16;
    const auto layout = protocol::parse_gyro_can_layout("counter_bits: 16\n", "layout16.yaml");
    ASSERT_EQ(layout.counter_bits, 16);
    start(params, layout);
    ASSERT_TRUE(gyro_->zero().ok());
    clock_.sleep_for(5ms);
    ASSERT_TRUE(gyro_->start_stream(100.0).ok());
    ASSERT_TRUE(station_->move_to(30.0, 60.0).ok());
    const auto samples = stream_for(20, 100.0);
    ASSERT_EQ(samples.size(), 200U);
    // At ≤ 60 °/s a 10 ms step is ≤ 0.6° = 1660.8 counts, well inside half of 2^16.
    for (std::size_t i = 1; i < samples.size(); ++i) {
        const std::int64_t step = samples[i].counts - samples[i - 1].counts;
        EXPECT_GE(step, 0);
        EXPECT_LE(step, 1661);
    }
    // 30° · 2768 = 83040 counts > 65536: the 16-bit register wrapped at least once on the way.
    EXPECT_EQ(samples.back().counts, 83040);
    EXPECT_EQ(latched(8).counts, 83040);
}

TEST_F(CanGyroDriver, BusOffErrorFrameIsAFault) {
    start();
    faults_.error_frames = 1;
    Result<std::vector<GyroSample>> r = std::vector<GyroSample>{};
    const auto deadline = std::chrono::steady_clock::now() + 3s;
    while (r.ok() && std::chrono::steady_clock::now() < deadline) {
        r = gyro_->take_samples();
        std::this_thread::sleep_for(1ms);
    }
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::fault);
    EXPECT_EQ(gyro_->state(), DeviceState::fault);
    EXPECT_EQ(gyro_->error_frames(), 1U);
    EXPECT_EQ(gyro_->stats().errors, 1U);
    // Nothing more is accepted in the fault state…
    EXPECT_EQ(gyro_->software_trigger(1).error().code, Errc::invalid_state);
    // …until a reconnect, which opens a fresh carrier.
    ASSERT_TRUE(gyro_->connect().ok());
    ASSERT_TRUE(gyro_->activate().ok());
    EXPECT_EQ(gyro_->stats().reconnects, 1U);
    ASSERT_TRUE(gyro_->zero().ok());
    EXPECT_EQ(latched(2).counts, 0);  // the table has not moved since the zero
}

TEST_F(CanGyroDriver, ReadLatchedTimesOutOnStationTime) {
    start();
    const auto t0 = clock_.now();
    auto s = gyro_->read_latched(99, 0.2s);  // never triggered
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::timeout);
    // Waits are polls of 10 ms on the virtual clock: 0.2 s passes, and no more than one step.
    const double waited = seconds_between(t0, clock_.now());
    EXPECT_GE(waited, 0.2);
    EXPECT_LE(waited, 0.2 + 0.0101);
    EXPECT_EQ(gyro_->stats().timeouts, 1U);
    EXPECT_EQ(gyro_->state(), DeviceState::active);  // a timeout is not a fault
}

TEST(CanGyroDriverAlone, ConnectWithoutADaqTimesOut) {
    VirtualClock clock;
    int fds[2];
    ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
    gyrocal::test::RawFd silent(fds[0]);
    gyrocal::test::RawFd mine(fds[1]);
    SocketCanGyro gyro("gyro", clock, CanGyroOptions{}, socketpair_carrier_factory(mine.get()));
    const auto r = gyro.connect();
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::timeout);
    EXPECT_NE(r.error().message.find("status"), std::string::npos) << r.error().message;
    EXPECT_EQ(gyro.state(), DeviceState::unconfigured);
}

}  // namespace
}  // namespace gyrocal::drivers
