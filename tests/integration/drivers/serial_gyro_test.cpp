// serial-gyro against the simulator's SerialGyroServer on a pty, on one VirtualClock with the
// SimStation. Quiet params: K_true = K_nominal = 2768 counts/°, no bias, noise or Earth rate, so
// the count at a sensed angle θ is ⌊2768·θ⌋ and the angle output is θ.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <thread>

#include "gyrocal/drivers/serial/framed_gyro.hpp"
#include "gyrocal/drivers/serial/line_turntable.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "gyrocal/sim/serial_gyro_server.hpp"
#include "quiet_params.hpp"

namespace gyrocal::drivers::serial {
namespace {

using namespace std::chrono_literals;

GyroParams gyro_params(const std::string& device, int bits = 32) {
    GyroParams p;
    p.link.device = device;
    p.link.timeout_ms = 200;
    p.link.retries = 2;
    p.link.poll_interval_ms = 10;
    p.link.reconnect_ms = 0;  // a hung-up test pty is gone for good: one try to reopen it
    p.counter_bits = bits;
    return p;
}

sim::SimParams sim_params(int bits = 32) {
    sim::SimParams p = sim::test::quiet_params();
    p.gyro.counter_bits = bits;
    return p;
}

class SerialGyroBase : public ::testing::Test {
  protected:
    explicit SerialGyroBase(int bits) : bits_(bits) {}
    void SetUp() override {
        server_.start();
        ASSERT_TRUE(gyro_.connect().ok());
        ASSERT_TRUE(gyro_.activate().ok());
    }
    void TearDown() override {
        gyro_.disconnect();
        server_.stop();
    }
    // Streamed samples arrive from the server's thread a few real milliseconds after the
    // station clock moved: gather until `n` are in (or a real second has passed).
    std::vector<GyroSample> gather(std::size_t n) {
        std::vector<GyroSample> all;
        const auto give_up = std::chrono::steady_clock::now() + 2s;
        while (all.size() < n && std::chrono::steady_clock::now() < give_up) {
            auto got = gyro_.take_samples();
            EXPECT_TRUE(got.ok());
            if (!got.ok()) {
                break;
            }
            all.insert(all.end(), got.value().begin(), got.value().end());
            std::this_thread::sleep_for(2ms);
        }
        return all;
    }

    int bits_;
    VirtualClock clock_;
    sim::SimStation station_{sim_params(bits_), clock_};
    sim::LinkFaults faults_;
    sim::SerialGyroServer server_{station_, faults_};
    FramedGyro gyro_{"gyro", gyro_params(server_.endpoint(), bits_), clock_};
};

class SerialGyro : public SerialGyroBase {
  protected:
    SerialGyro() : SerialGyroBase(32) {}
};

class SerialGyro16 : public SerialGyroBase {
  protected:
    SerialGyro16() : SerialGyroBase(16) {}
};

TEST_F(SerialGyro, LatchedSampleAtThirtyDegrees) {
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);  // 30° is a 1 s triangle at 120 °/s²
    ASSERT_TRUE(gyro_.software_trigger(7).ok());
    auto s = gyro_.read_latched(7, 1s);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    // 30° · 2768 counts/° = 83040 counts; the angle output is 30°.
    EXPECT_EQ(s.value().counts, 83040);
    EXPECT_NEAR(s.value().angle.deg(), 30.0, 1e-9);
    ASSERT_TRUE(s.value().trigger.has_value());
    EXPECT_EQ(*s.value().trigger, 7U);
    EXPECT_EQ(s.value().status, GyroStatus{});  // the sim's instrument: warm, no fault
    // The same against the sim's truth: ⌊K_true · sensed⌋.
    const sim::Truth truth = station_.truth();
    EXPECT_NEAR(truth.sensed_deg, 30.0, 1e-9);
    EXPECT_EQ(s.value().counts,
              static_cast<std::int64_t>(std::floor(truth.k_true * truth.sensed_deg + 1e-9)));
}

TEST_F(SerialGyro, CountsAreRelativeToTheLastZero) {
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(station_.move_to(40.0, 60.0).ok());
    clock_.sleep_for(2s);
    ASSERT_TRUE(gyro_.software_trigger(8).ok());
    auto s = gyro_.read_latched(8, 1s);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    // 10° since the zero: 27680 counts, 10° of angle output.
    EXPECT_EQ(s.value().counts, 27680);
    EXPECT_NEAR(s.value().angle.deg(), 10.0, 1e-9);
}

TEST_F(SerialGyro, ATableTriggerLatchesTheGyroAtTheSameInstant) {
    sim::LinkFaults table_faults;
    sim::LineTurntableServer table_server{station_, table_faults};
    table_server.start();
    TurntableParams tp;
    tp.link.device = table_server.endpoint();
    tp.link.timeout_ms = 200;
    LineTurntable table{"turntable", tp, clock_};
    ASSERT_TRUE(table.connect().ok());
    ASSERT_TRUE(table.activate().ok());
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(table.move_to(Angle::degrees(360.0), AngularRate::deg_per_s(60.0)).ok());
    clock_.sleep_for(3s);  // 15° + 60·2.5 = 165°
    ASSERT_TRUE(table.request_latch(11).ok());
    auto g = gyro_.read_latched(11, 1s);
    ASSERT_TRUE(g.ok()) << g.error().describe();
    auto t = table.latched_position(11);
    ASSERT_TRUE(t.ok()) << t.error().describe();
    EXPECT_NEAR(t.value().angle.deg(), 165.0, 1e-9);
    // 165° · 2768 = 456720 counts.
    EXPECT_EQ(g.value().counts, 456720);
    EXPECT_NEAR(g.value().angle.deg(), 165.0, 1e-9);
    table.disconnect();
    table_server.stop();
}

TEST_F(SerialGyro, StreamsSamplesWithSequenceNumbersAndTrueCounts) {
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(gyro_.start_stream(100.0).ok());
    ASSERT_TRUE(station_.move_to(30.0, 60.0).ok());
    clock_.sleep_for(2s);
    // 100 Hz for 2 s: ticks at 0.01 … 2.00 s, 200 samples.
    const auto samples = gather(200);
    ASSERT_EQ(samples.size(), 200U);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const GyroSample& s = samples[i];
        EXPECT_EQ(s.status, GyroStatus{});  // streamed, warm, no fault
        EXPECT_EQ(s.lost_before, 0U);
        EXPECT_FALSE(s.trigger.has_value());
        if (i > 0) {
            EXPECT_EQ(s.sequence, samples[i - 1].sequence + 1);
        }
        // counts = ⌊2768·θ⌋ and the angle output is θ (resolved to 1/64 count): within a count.
        EXPECT_LE(std::abs(static_cast<double>(s.counts) - 2768.0 * s.angle.deg()), 1.0);
    }
    // The last one, at t = 2 s, sees the table at rest at 30°: 83040 counts.
    EXPECT_EQ(samples.back().counts, 83040);
    ASSERT_TRUE(gyro_.stop_stream().ok());
    EXPECT_EQ(gyro_.stats().frames_lost, 0U);
}

TEST_F(SerialGyro, LostSamplesAreCountedExactly) {
    ASSERT_TRUE(gyro_.start_stream(200.0).ok());
    clock_.sleep_for(50ms);  // 200 Hz: 10 samples
    const auto before = gather(10);
    ASSERT_EQ(before.size(), 10U);
    faults_.lose_frames = 3;
    clock_.sleep_for(50ms);  // 10 more, of which the first 3 are dropped on the wire
    const auto after = gather(7);
    ASSERT_EQ(after.size(), 7U);
    EXPECT_EQ(after.front().lost_before, 3U);
    EXPECT_EQ(after.front().sequence, before.back().sequence + 4);  // 3 missing in between
    for (std::size_t i = 1; i < after.size(); ++i) {
        EXPECT_EQ(after[i].lost_before, 0U);
    }
    EXPECT_EQ(gyro_.stats().frames_lost, 3U);
}

// A 1° move at 10 °/s across the counter's wrap, streamed at 200 Hz: at most 10/200 · 2768
// = 138.4 counts between samples, and 2768 counts at the end. A jump of 2^bits would show.
void expect_smooth_wrap(const std::vector<GyroSample>& samples) {
    ASSERT_GE(samples.size(), 2U);
    for (std::size_t i = 1; i < samples.size(); ++i) {
        const std::int64_t step = samples[i].counts - samples[i - 1].counts;
        EXPECT_GE(step, 0) << "at sample " << i;
        EXPECT_LE(step, 139) << "at sample " << i;
    }
    // The first tick, 5 ms into the move, finds the table at ½·120·0.005² = 0.0015°:
    // ⌊2768 · 0.0015⌋ = ⌊4.152⌋ = 4 counts. The last, at rest 1° on: 2768 counts.
    EXPECT_EQ(samples.front().counts, 4);
    EXPECT_EQ(samples.back().counts, 2768);
}

TEST_F(SerialGyro, ACounterWrapIsUnwrappedWithNoJump) {
    station_.set_counter_near_wrap(100);  // raw counter at 2^32 − 100
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(gyro_.start_stream(200.0).ok());
    ASSERT_TRUE(station_.move_by(1.0, 10.0).ok());
    // 1° at 10 °/s: ramps of 1/12 s (0.4167° each) and 1/60 s of cruise, 0.1833 s in all.
    // 1.5 s at 200 Hz: ticks at 0.005 … 1.5 s, 300 samples.
    clock_.sleep_for(1500ms);
    const auto samples = gather(300);
    ASSERT_EQ(samples.size(), 300U);
    expect_smooth_wrap(samples);
}

TEST_F(SerialGyro16, ASixteenBitCounterWrapIsUnwrappedWithNoJump) {
    station_.set_counter_near_wrap(100);  // raw counter at 65536 − 100
    ASSERT_TRUE(gyro_.zero().ok());
    ASSERT_TRUE(gyro_.start_stream(200.0).ok());
    ASSERT_TRUE(station_.move_by(1.0, 10.0).ok());
    clock_.sleep_for(1500ms);
    const auto samples = gather(300);
    ASSERT_EQ(samples.size(), 300U);
    expect_smooth_wrap(samples);
}

TEST_F(SerialGyro, GarbageIsSkippedAndCountedInBytes) {
    faults_.garbage_replies = 1;
    ASSERT_TRUE(gyro_.zero().ok());
    // The sim's noise burst "\x07#~?\x15\xA5noise\x7F\r\n" is 14 bytes, none part of a frame
    // (its 0xA5 is followed by 'n', not 0x5A).
    const DeviceStats st = gyro_.stats();
    EXPECT_EQ(st.garbage, 14U);
    EXPECT_EQ(st.bad_checksums, 0U);
    EXPECT_EQ(st.retries, 0U);
}

TEST_F(SerialGyro, ABadCrcIsRejectedAndTheCommandRetried) {
    faults_.corrupt_replies = 1;
    // The zero's ack arrives with a broken CRC and is dropped: no ack within 200 ms, the zero
    // is sent again and acknowledged.
    ASSERT_TRUE(gyro_.zero().ok());
    DeviceStats st = gyro_.stats();
    EXPECT_EQ(st.bad_checksums, 1U);
    EXPECT_EQ(st.timeouts, 1U);
    EXPECT_EQ(st.retries, 1U);
    EXPECT_EQ(st.errors, 0U);
    // A damaged trigger ack is not resent: its latched sample proves the trigger arrived.
    faults_.corrupt_replies = 1;
    ASSERT_TRUE(gyro_.software_trigger(9).ok());
    auto s = gyro_.read_latched(9, 1s);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    EXPECT_EQ(s.value().counts, 0);
    st = gyro_.stats();
    EXPECT_EQ(st.bad_checksums, 2U);
    EXPECT_EQ(st.retries, 1U);
}

TEST_F(SerialGyro, ReadLatchedTimesOutOnTheStationClock) {
    const auto t0 = clock_.now();
    auto s = gyro_.read_latched(5, 100ms);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.error().code, Errc::timeout);
    // Polls every 10 ms of station time: it gives up at the first poll at or past 100 ms.
    EXPECT_GE(clock_.now() - t0, 100ms);
    EXPECT_LE(clock_.now() - t0, 110ms);
    EXPECT_EQ(gyro_.state(), DeviceState::active);
}

TEST_F(SerialGyro, AHangUpIsALostDevice) {
    faults_.close_next = 1;
    auto r = gyro_.software_trigger(3);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_EQ(gyro_.state(), DeviceState::fault);
    auto again = gyro_.take_samples();
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.error().code, Errc::invalid_state);
}

TEST_F(SerialGyro, TriggerIdsMustFitTheWire) {
    auto zero_id = gyro_.software_trigger(0);  // reserved for the zero's baseline
    ASSERT_FALSE(zero_id.ok());
    EXPECT_EQ(zero_id.error().code, Errc::not_supported);
    auto wide = gyro_.software_trigger(70000);  // above the u16 field
    ASSERT_FALSE(wide.ok());
    EXPECT_EQ(wide.error().code, Errc::not_supported);
}

}  // namespace
}  // namespace gyrocal::drivers::serial
