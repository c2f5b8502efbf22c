// The watchdog's policy (daemon/gyrocald watchdog.hpp) on times given by the test.

#include "gyrocal/daemon/watchdog.hpp"

#include <gtest/gtest.h>

namespace gyrocal::daemon {
namespace {

using namespace std::chrono_literals;
using Beats = std::vector<std::pair<std::string, Watchdog::Clock::time_point>>;

const Watchdog::Clock::time_point kT0 = Watchdog::Clock::time_point{} + 1000s;

TEST(Watchdog, WithoutSystemdThereIsNoPingAndTheTickIsHalfASecond) {
    const Watchdog w(std::nullopt, 120.0);
    EXPECT_FALSE(w.ping_due(kT0, {}));
    EXPECT_EQ(w.tick_period(), 500ms);
}

TEST(Watchdog, TheTickIsAQuarterOfAShortInterval) {
    EXPECT_EQ(Watchdog(1s, 120.0).tick_period(), 250ms);  // 1 s / 4
    EXPECT_EQ(Watchdog(2s, 120.0).tick_period(), 500ms);  // 2 s / 4 = the 500 ms cap
    EXPECT_EQ(Watchdog(30s, 120.0).tick_period(), 500ms);
}

TEST(Watchdog, ItPingsAtMostEveryHalfInterval) {
    Watchdog w(2s, 120.0);
    ASSERT_TRUE(w.ping_due(kT0, {}));  // never pinged yet
    w.pinged(kT0);
    EXPECT_FALSE(w.ping_due(kT0 + 999ms, {}));  // half of 2 s is 1 s
    EXPECT_TRUE(w.ping_due(kT0 + 1s, {}));
}

TEST(Watchdog, ASilentSessionWithholdsThePing) {
    const Watchdog w(2s, 120.0);
    const Beats beats{{"live", kT0 - 5s}, {"stuck", kT0 - 121s}};
    EXPECT_EQ(w.stalled(kT0, beats), std::vector<std::string>{"stuck"});
    EXPECT_FALSE(w.ping_due(kT0, beats));
    // Exactly at the limit is not yet past it.
    const Beats edge{{"edge", kT0 - 120s}};
    EXPECT_TRUE(w.stalled(kT0, edge).empty());
    EXPECT_TRUE(w.ping_due(kT0, edge));
}

}  // namespace
}  // namespace gyrocal::daemon
