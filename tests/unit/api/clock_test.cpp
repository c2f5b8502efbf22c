#include "gyrocal/api/clock.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>

namespace gyrocal {
namespace {

using namespace std::chrono_literals;

TEST(VirtualClock, SleepAdvancesTimeAtOnce) {
    VirtualClock clock;
    const auto t0 = clock.now();
    const auto wall0 = std::chrono::steady_clock::now();
    clock.sleep_for(1h);
    // An hour of virtual time costs no wall time; a minute of wall time is a generous bound.
    EXPECT_LT(std::chrono::steady_clock::now() - wall0, 60s);
    EXPECT_EQ(clock.now() - t0, std::chrono::nanoseconds(1h));
    EXPECT_TRUE(clock.is_virtual());
}

TEST(VirtualClock, SleepUntilThePastDoesNotMoveTimeBackwards) {
    VirtualClock clock;
    clock.sleep_for(10s);
    const auto t = clock.now();
    clock.sleep_until(t - 5s);
    EXPECT_EQ(clock.now(), t);
    clock.sleep_until(t + 2500ms);
    EXPECT_DOUBLE_EQ(seconds_between(t, clock.now()), 2.5);
}

TEST(VirtualClock, NegativeAdvanceIsIgnored) {
    VirtualClock clock;
    clock.advance(-1s);
    EXPECT_EQ(clock.now().time_since_epoch().count(), 0);
}

TEST(VirtualClock, AdvanceToMovesForwardOnly) {
    VirtualClock clock;
    clock.advance_to(Clock::time_point{30s});
    EXPECT_EQ(clock.now(), Clock::time_point{30s});
    clock.advance_to(Clock::time_point{10s});  // earlier: ignored
    EXPECT_EQ(clock.now(), Clock::time_point{30s});
    clock.advance_to(Clock::time_point{30s});  // the same instant: unchanged
    EXPECT_EQ(clock.now(), Clock::time_point{30s});
    clock.advance_to(Clock::time_point{45500ms});
    EXPECT_DOUBLE_EQ(seconds_between(Clock::time_point{}, clock.now()), 45.5);
}

TEST(VirtualClock, IsUnpacedByDefault) {
    VirtualClock clock;
    EXPECT_EQ(clock.pace(), 0.0);
    clock.set_pace(-3.0);  // nonsense means "as fast as possible"
    EXPECT_EQ(clock.pace(), 0.0);
}

TEST(VirtualClock, PacedSleepTakesRealTimeAndAdvancesExactly) {
    VirtualClock clock;
    clock.set_pace(1000.0);
    EXPECT_EQ(clock.pace(), 1000.0);
    const auto t0 = clock.now();
    const auto wall0 = std::chrono::steady_clock::now();
    clock.sleep_for(2s);  // 2 s / 1000 = 2 ms of real time
    const auto wall = std::chrono::steady_clock::now() - wall0;
    EXPECT_GE(wall, 2ms);  // a lower bound only: the machine may be slow, never faster
    EXPECT_EQ(clock.now() - t0, std::chrono::nanoseconds(2s));
}

TEST(RealClock, IsMonotonicAndSleeps) {
    RealClock clock;
    const auto t0 = clock.now();
    clock.sleep_for(2ms);
    EXPECT_GE(clock.now() - t0, std::chrono::nanoseconds(2ms));
    EXPECT_FALSE(clock.is_virtual());
}

TEST(ScaledClock, RejectsNonPositiveSpeed) {
    EXPECT_THROW(ScaledClock(0.0), std::invalid_argument);
    EXPECT_THROW(ScaledClock(-2.0), std::invalid_argument);
}

TEST(ScaledClock, StationTimeRunsFasterThanWallTime) {
    ScaledClock clock(1000.0);
    const auto t0 = clock.now();
    const auto wall0 = std::chrono::steady_clock::now();
    clock.sleep_for(2s);  // 2 ms of wall time at ×1000
    const auto wall = std::chrono::steady_clock::now() - wall0;
    // At least the requested station time has passed, and far less wall time than that.
    EXPECT_GE(clock.now() - t0, std::chrono::nanoseconds(2s));
    EXPECT_LT(wall, 2s);
}

}  // namespace
}  // namespace gyrocal
