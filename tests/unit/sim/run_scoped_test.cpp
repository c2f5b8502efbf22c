// Run-scoped physics (sim.run_scoped): after begin_run(key), a station's readings depend on
// the run key and the time since begin_run only, never on what the station did before. That
// is what lets a session resumed after a crash repeat an uninterrupted one bit for bit, so the
// comparisons below are exact (EXPECT_EQ on doubles is the guarantee, not a tolerance).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {
namespace {

using namespace std::chrono_literals;

constexpr const char* kKey = "7.4/rate=60/repeat=2";

// Every error of the default station switched on: noise, bias state and positioning errors
// all make history matter unless the run restarts them.
SimParams noisy_params(bool run_scoped) {
    SimParams p;
    p.seed = 11;
    p.run_scoped = run_scoped;
    return p;
}

// Station seconds as the clock's nanoseconds since the begin_run instant. The station's times
// are whole nanoseconds since its epoch (the clock's 0 here) in a double, so rounding recovers
// them exactly; differences of integers are then exact too.
std::int64_t relative_ns(double station_t, Clock::time_point begin) {
    return std::llround(station_t * 1e9) - begin.time_since_epoch().count();
}

struct Record {
    std::vector<double> angles;          // gyro angle output, table positions, truth
    std::vector<std::int64_t> integers;  // counts, counters, relative times, sample counts
};

void record(Record& r, const GyroReading& g, Clock::time_point begin) {
    r.angles.push_back(g.angle_deg);
    r.angles.push_back(g.sensed_deg);
    r.integers.push_back(g.counts_total);
    r.integers.push_back(g.counter);
    r.integers.push_back(relative_ns(g.t, begin));
}

// Latches at a trigger and records the table's latch and the gyro's latched sample.
void latch(SimStation& s, std::uint32_t id, int port, Clock::time_point begin, Record& r) {
    s.trigger(id);
    const auto l = s.table_latch();
    ASSERT_TRUE(l.has_value());
    EXPECT_EQ(l->trigger_id, id);
    r.angles.push_back(l->position_deg);
    r.integers.push_back(relative_ns(l->t, begin));
    const auto samples = s.daq_drain(port);
    r.integers.push_back(static_cast<std::int64_t>(samples.size()));
    ASSERT_EQ(samples.size(), 1U);
    EXPECT_TRUE(samples[0].latched);
    EXPECT_EQ(samples[0].trigger_id, id);
    record(r, samples[0].reading, begin);
}

// One run as the runner would measure it: the table to 0°, zero both, then a 7.4-style walk
// with latches at rest and in motion, and a stream.
Record measure_run(SimStation& s, VirtualClock& clock, int port, const std::string& key) {
    Record r;
    s.begin_run(key);
    const auto begin = clock.now();
    EXPECT_TRUE(s.move_to(0.0, 60.0).ok());
    clock.sleep_for(60s);  // long enough from ~2100° too (a continuous table's unwrapped angle)
    EXPECT_TRUE(s.zero_table().ok());
    s.daq_zero();
    latch(s, 1, port, begin, r);
    EXPECT_TRUE(s.move_to(90.0, 60.0).ok());
    clock.sleep_for(5s);
    latch(s, 2, port, begin, r);
    EXPECT_TRUE(s.move_by(90.0, 30.0).ok());
    clock.sleep_for(1500ms);  // mid-move
    const TableSnapshot moving = s.table();
    r.angles.push_back(moving.position_deg);
    r.angles.push_back(moving.rate_deg_s);
    r.integers.push_back(relative_ns(moving.t, begin));
    latch(s, 3, port, begin, r);
    clock.sleep_for(20s);
    latch(s, 4, port, begin, r);
    s.daq_stream(port, 200.0);
    clock.sleep_for(250ms);
    s.daq_stream(port, 0.0);
    const auto streamed = s.daq_drain(port);
    r.integers.push_back(static_cast<std::int64_t>(streamed.size()));
    for (const auto& sample : streamed) {
        record(r, sample.reading, begin);
    }
    clock.sleep_for(600s);  // the Gauss–Markov bias and ARW have had time to wander
    latch(s, 5, port, begin, r);
    const Truth t = s.truth();
    r.angles.push_back(t.table_true_deg);
    r.angles.push_back(t.table_position_deg);
    r.angles.push_back(t.bias_deg_h);
    r.integers.push_back(static_cast<std::int64_t>(t.moves));
    return r;
}

// A different past: moves, a spin of many turns, a re-pointing and back, a stream left
// undrained, a counter fault, and hours of time.
void live_a_history(SimStation& s, VirtualClock& clock, int port) {
    ASSERT_TRUE(s.move_to(123.4, 100.0).ok());
    clock.sleep_for(30s);
    ASSERT_TRUE(s.spin(20.0).ok());
    clock.sleep_for(100s);
    ASSERT_TRUE(s.stop().ok());
    clock.sleep_for(10s);
    ASSERT_TRUE(s.set_pointing(Pointing::north).ok());
    clock.sleep_for(25s);
    ASSERT_TRUE(s.set_pointing(Pointing::up).ok());
    clock.sleep_for(25s);
    s.daq_zero();
    s.trigger(99);
    s.set_counter_near_wrap(10);
    s.daq_stream(port, 200.0);
    clock.sleep_for(2s);
    s.daq_stream(port, 0.0);  // 400 samples left in the queue
    ASSERT_TRUE(s.move_by(-45.0, 10.0).ok());
    clock.sleep_for(3h);
}

TEST(RunScoped, ReadingsDependOnlyOnTheRun) {
    VirtualClock clock_a;
    SimStation a(noisy_params(true), clock_a);
    const int port_a = a.open_daq_port();
    live_a_history(a, clock_a, port_a);
    const Record ra = measure_run(a, clock_a, port_a, kKey);

    VirtualClock clock_b;
    SimStation b(noisy_params(true), clock_b);
    const int port_b = b.open_daq_port();
    clock_b.sleep_for(5500ms);  // begins its run at another absolute time
    const Record rb = measure_run(b, clock_b, port_b, kKey);

    ASSERT_EQ(ra.angles.size(), rb.angles.size());
    ASSERT_EQ(ra.integers.size(), rb.integers.size());
    for (std::size_t i = 0; i < ra.angles.size(); ++i) {
        EXPECT_EQ(ra.angles[i], rb.angles[i]) << "angle " << i;
    }
    for (std::size_t i = 0; i < ra.integers.size(); ++i) {
        EXPECT_EQ(ra.integers[i], rb.integers[i]) << "integer " << i;
    }
}

TEST(RunScoped, AnotherRunKeyGivesOtherNoise) {
    VirtualClock clock_a;
    SimStation a(noisy_params(true), clock_a);
    const Record ra = measure_run(a, clock_a, a.open_daq_port(), kKey);
    VirtualClock clock_b;
    SimStation b(noisy_params(true), clock_b);
    const Record rb = measure_run(b, clock_b, b.open_daq_port(), "7.4/rate=60/repeat=3");
    ASSERT_EQ(ra.angles.size(), rb.angles.size());
    // The gyro's angle output of the last latch (after 600 s of bias and ARW), and the bias.
    EXPECT_NE(ra.angles.back(), rb.angles.back());  // bias_deg_h
    EXPECT_NE(ra.angles, rb.angles);
    EXPECT_NE(ra.integers, rb.integers);
}

TEST(RunScoped, OffKeepsTheContinuousPhysics) {
    // begin_run does nothing: a station that calls it reads exactly like one that does not.
    VirtualClock clock_a;
    SimStation a(noisy_params(false), clock_a);
    const Record ra = measure_run(a, clock_a, a.open_daq_port(), kKey);
    VirtualClock clock_b;
    SimStation b(noisy_params(false), clock_b);
    const Record rb = measure_run(b, clock_b, b.open_daq_port(), "another/key");
    EXPECT_EQ(ra.angles, rb.angles);
    EXPECT_EQ(ra.integers, rb.integers);

    // And history matters, as it always has.
    VirtualClock clock_c;
    SimStation c(noisy_params(false), clock_c);
    const int port_c = c.open_daq_port();
    live_a_history(c, clock_c, port_c);
    c.daq_drain(port_c);  // without run scope, the history's samples are still queued
    const Record rc = measure_run(c, clock_c, port_c, kKey);
    ASSERT_EQ(ra.angles.size(), rc.angles.size());
    EXPECT_NE(ra.angles, rc.angles);
}

TEST(RunScoped, BeginRunRestartsTheTableAndGyroButNotStationTime) {
    VirtualClock clock;
    SimStation s(noisy_params(true), clock);
    const int port = s.open_daq_port();
    ASSERT_TRUE(s.spin(100.0).ok());
    clock.sleep_for(36s);  // about ten turns: the unwrapped angle is near 3550°
    ASSERT_TRUE(s.stop().ok());
    clock.sleep_for(5s);
    ASSERT_TRUE(s.set_pointing(Pointing::east).ok());
    clock.sleep_for(30s);
    s.trigger(1);
    ASSERT_GT(s.truth().table_true_deg, 3000.0);

    s.begin_run(kKey);
    const double begin = s.now_s();
    EXPECT_EQ(begin, 71.0);
    const Truth t = s.truth();
    EXPECT_EQ(t.t, begin);  // station time stays absolute
    EXPECT_EQ(t.table_true_deg, 0.0);
    EXPECT_EQ(t.table_position_deg, 0.0);
    EXPECT_EQ(t.sensed_deg, 0.0);
    EXPECT_EQ(t.moves, 0U);
    const TableSnapshot table = s.table();
    EXPECT_EQ(table.t, begin);
    EXPECT_EQ(table.pointing, Pointing::east);  // the pointing in effect is kept
    EXPECT_FALSE(table.status.pointing_busy);
    EXPECT_TRUE(table.status.ready);
    EXPECT_FALSE(s.table_latch().has_value());  // the latch from before is gone
    EXPECT_TRUE(s.daq_drain(port).empty());     // and so is the pending latched sample

    clock.sleep_for(2500ms);
    s.trigger(2);
    const auto latched = s.daq_drain(port);
    ASSERT_EQ(latched.size(), 1U);
    EXPECT_EQ(latched[0].reading.t, 73.5);
    EXPECT_EQ(s.table_latch()->t, 73.5);
    EXPECT_EQ(s.environment().t, 73.5);
}

TEST(RunScoped, DroppedSamplesLeaveNoGapInTheSequence) {
    VirtualClock clock;
    SimStation s(noisy_params(true), clock);
    const int port = s.open_daq_port();
    s.daq_stream(port, 100.0);
    clock.sleep_for(1s);
    const auto before = s.daq_drain(port);
    ASSERT_EQ(before.size(), 100U);  // ticks n/100 s for n = 1 … 100
    clock.sleep_for(500ms);          // 50 more, never read
    s.begin_run(kKey);
    clock.sleep_for(100ms);
    const auto after = s.daq_drain(port);
    // Still streaming, on the grid of the new origin: ticks at +10 ms … +100 ms.
    ASSERT_EQ(after.size(), 10U);
    EXPECT_EQ(after.front().sequence, before.back().sequence + 1);
    EXPECT_EQ(std::llround(after.front().reading.t * 1e9), 1'510'000'000);
}

}  // namespace
}  // namespace gyrocal::sim
