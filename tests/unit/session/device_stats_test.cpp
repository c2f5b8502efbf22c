// The devices' statistics as the record shows them (issue 10): a run's own counts, the totals
// over a session's runs, and the line an operator reads.

#include "gyrocal/session/device_stats.hpp"

#include <gtest/gtest.h>

namespace gyrocal::session {
namespace {

drivers::DeviceStats counts(std::uint64_t requests, std::uint64_t retries, std::uint64_t timeouts,
                            std::uint64_t lost) {
    drivers::DeviceStats s;
    s.requests = requests;
    s.retries = retries;
    s.timeouts = timeouts;
    s.frames_lost = lost;
    return s;
}

TEST(DeviceStats, ARunsCountsAreTheDifferenceOverTheRun) {
    drivers::DeviceStats before = counts(100, 1, 0, 0);
    before.last_error = "gyro: no sample latched at trigger 4";
    drivers::DeviceStats after = counts(130, 3, 2, 5);
    after.last_error = before.last_error;
    const auto d = stats_since(after, before);
    EXPECT_EQ(d.requests, 30U);  // 130 - 100
    EXPECT_EQ(d.retries, 2U);    // 3 - 1
    EXPECT_EQ(d.timeouts, 2U);
    EXPECT_EQ(d.frames_lost, 5U);
    EXPECT_EQ(d.last_error, "");  // the same error as before the run: not this run's

    after.last_error = "gyro: hung up";
    EXPECT_EQ(stats_since(after, before).last_error, "gyro: hung up");
}

TEST(DeviceStats, ADeviceMadeAfreshCountsFromZero) {
    // A counter below its base means the device was made again: its counts are the run's.
    const auto d = stats_since(counts(7, 0, 1, 0), counts(100, 2, 0, 0));
    EXPECT_EQ(d.requests, 7U);
    EXPECT_EQ(d.timeouts, 1U);
    EXPECT_EQ(d.retries, 0U);
}

TEST(DeviceStats, TotalsSumEveryRunPerRoleInTheOrderTheRolesCome) {
    std::vector<journal::RunDeviceStats> runs;
    runs.push_back({"r0", "turntable", "table", counts(10, 1, 0, 0)});
    runs.push_back({"r0", "gyro", "daq", counts(20, 0, 1, 2)});
    drivers::DeviceStats late = counts(30, 2, 0, 0);
    late.last_error = "turntable: checksum";
    runs.push_back({"r1", "turntable", "table", late});
    runs.push_back({"r1", "gyro", "daq", counts(5, 0, 0, 3)});
    const auto t = stats_totals(runs);
    ASSERT_EQ(t.size(), 2U);
    EXPECT_EQ(t[0]["role"], "turntable");
    EXPECT_EQ(t[0]["runs"], 2);
    EXPECT_EQ(t[0]["requests"], 40);  // 10 + 30
    EXPECT_EQ(t[0]["retries"], 3);    // 1 + 2
    EXPECT_EQ(t[0]["last_error"], "turntable: checksum");
    EXPECT_EQ(t[1]["role"], "gyro");
    EXPECT_EQ(t[1]["requests"], 25);    // 20 + 5
    EXPECT_EQ(t[1]["frames_lost"], 5);  // 2 + 3
    EXPECT_EQ(t[1]["timeouts"], 1);
    EXPECT_EQ(t[1]["last_error"], "");
}

TEST(DeviceStats, TheLineNamesTheCountsThatAreNotZeroAndTheLastError) {
    drivers::DeviceStats s = counts(1204, 2, 1, 0);
    s.reconnects = 1;
    s.last_error = "turntable: /dev/ttyUSB0 hung up";
    EXPECT_EQ(stats_line(stats_json(s, false)),
              "requests 1204, timeouts 1, retries 2, reconnects 1; last error: turntable: "
              "/dev/ttyUSB0 hung up");
    EXPECT_EQ(stats_line(stats_json(counts(3, 0, 0, 0), true)), "requests 3");
}

}  // namespace
}  // namespace gyrocal::session
