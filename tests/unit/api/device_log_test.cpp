// The loggers a host lends its devices: named children of the host's log, and the rate limit in
// front of its sinks, on a VirtualClock stepped by hand (no test here waits on real time).

#include "gyrocal/api/device_log.hpp"

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <chrono>
#include <thread>
#include <vector>

#include "gyrocal/api/plugin.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

struct Line {
    std::string logger;
    spdlog::level::level_enum level;
    std::string text;
};

// The host's log: every line its sinks were given, in order.
class DeviceLogTest : public ::testing::Test {
  protected:
    std::shared_ptr<spdlog::logger> host_log(const std::string& name = "") {
        auto log = std::make_shared<spdlog::logger>(name, lines_);
        log->set_level(spdlog::level::trace);
        return log;
    }
    std::vector<Line> lines() const {
        std::vector<Line> out;
        for (const auto& m : lines_->last_raw()) {
            out.push_back({std::string{m.logger_name.data(), m.logger_name.size()}, m.level,
                           std::string{m.payload.data(), m.payload.size()}});
        }
        return out;
    }

    VirtualClock clock_;
    std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> lines_ =
        std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(10000);
};

TEST(LogLineShape, EveryRunOfDigitsIsOneHash) {
    EXPECT_EQ(log_line_shape("read of 14 registers at 17 failed (errno 110)"),
              "read of # registers at # failed (errno #)");
    EXPECT_EQ(log_line_shape("tcp 127.0.0.1:502"), "tcp #.#.#.#:#");
    EXPECT_EQ(log_line_shape("no digits"), "no digits");
    EXPECT_EQ(log_line_shape(""), "");
}

TEST_F(DeviceLogTest, AChildOfTheHostsLogCarriesBothNames) {
    auto parent = host_log("bay-2");
    parent->set_level(spdlog::level::warn);
    auto table = make_device_logger(parent, "turntable", {}, clock_);
    EXPECT_EQ(table->name(), "bay-2.turntable");
    EXPECT_EQ(table->level(), spdlog::level::warn);  // the host's level
    table->info("not at the host's level");
    table->warn("link lost");
    const auto got = lines();
    ASSERT_EQ(got.size(), 1U);
    EXPECT_EQ(got[0].logger, "bay-2.turntable");
    EXPECT_EQ(got[0].level, spdlog::level::warn);
    EXPECT_EQ(got[0].text, "link lost");
    // A host log without a name: the device's role alone.
    EXPECT_EQ(make_device_logger(host_log(), "gyro", {}, clock_)->name(), "gyro");
}

TEST_F(DeviceLogTest, WithoutAHostLogTheLinesGoNowhere) {
    auto orphan = make_device_logger(nullptr, "turntable", {}, clock_);
    EXPECT_EQ(orphan->name(), "turntable");
    orphan->error("nobody hears this");  // no sink, no crash
    EXPECT_TRUE(orphan->sinks().empty());
    EXPECT_TRUE(lines().empty());
}

TEST_F(DeviceLogTest, ADeviceFailingEvery20msPassesNLinesThenASummary) {
    auto table = make_device_logger(host_log(), "turntable", {3, 1s}, clock_);
    // 50 failures at 0, 20, …, 980 ms: all in the window opened at 0, so the first 3 pass and
    // 47 are held back. The 51st, at 1000 ms, opens the next window: the summary of the 47,
    // then the line itself.
    for (int i = 0; i < 51; ++i) {
        table->warn("read of 14 registers at 17 failed: timed out (attempt {})", i + 1);
        clock_.advance(20ms);
    }
    const auto got = lines();
    ASSERT_EQ(got.size(), 5U);
    EXPECT_EQ(got[0].text, "read of 14 registers at 17 failed: timed out (attempt 1)");
    EXPECT_EQ(got[2].text, "read of 14 registers at 17 failed: timed out (attempt 3)");
    EXPECT_EQ(got[3].text,
              "suppressed 47 similar lines in 1 s; the last: read of 14 registers at 17 failed: "
              "timed out (attempt 50)");
    EXPECT_EQ(got[3].logger, "turntable");
    EXPECT_EQ(got[3].level, spdlog::level::warn);
    EXPECT_EQ(got[4].text, "read of 14 registers at 17 failed: timed out (attempt 51)");
}

TEST_F(DeviceLogTest, AnHourOfFailuresEvery20msStaysAFewLinesAWindow) {
    auto table = make_device_logger(host_log(), "turntable", {3, 10s}, clock_);
    // 3600 s / 20 ms = 180000 failures in 360 windows of 10 s: 3 lines each, and a summary
    // of the other 497 at the start of every window but the first: 360 * 3 + 359 = 1439.
    for (int i = 0; i < 180000; ++i) {
        table->error("cannot open tcp 192.0.2.10:502 unit 1: No route to host (errno 113)");
        clock_.advance(20ms);
    }
    const auto got = lines();
    EXPECT_EQ(got.size(), 1439U);
    EXPECT_EQ(got[3].text,
              "suppressed 497 similar lines in 10 s; the last: cannot open tcp 192.0.2.10:502 "
              "unit 1: No route to host (errno 113)");
}

TEST_F(DeviceLogTest, EachShapeLevelAndDeviceHasItsOwnLimit) {
    auto parent = host_log();
    auto table = make_device_logger(parent, "turntable", {1, 1s}, clock_);
    auto gyro = make_device_logger(parent, "gyro", {1, 1s}, clock_);
    table->warn("read at 17 failed");
    table->warn("read at 30 failed");   // the same shape: held back
    table->warn("cannot open tcp");     // another shape
    table->error("read at 17 failed");  // another level
    gyro->warn("read at 17 failed");    // another device
    const auto got = lines();
    ASSERT_EQ(got.size(), 4U);
    EXPECT_EQ(got[0].text, "read at 17 failed");
    EXPECT_EQ(got[1].text, "cannot open tcp");
    EXPECT_EQ(got[2].level, spdlog::level::err);
    EXPECT_EQ(got[3].logger, "gyro");
}

TEST_F(DeviceLogTest, FlushSaysWhatAnEndedWindowHeldBack) {
    auto table = make_device_logger(host_log(), "turntable", {1, 1s}, clock_);
    table->warn("link lost");
    table->warn("link lost");
    table->warn("link lost");
    table->flush();  // the window is still open: nothing to say yet
    ASSERT_EQ(lines().size(), 1U);
    clock_.advance(1s);
    table->flush();  // the device fell silent: the summary does not wait for its next line
    const auto got = lines();
    ASSERT_EQ(got.size(), 2U);
    EXPECT_EQ(got[1].text, "suppressed 2 similar lines in 1 s; the last: link lost");
}

TEST_F(DeviceLogTest, WhatWasHeldBackIsSaidWhenTheLoggerGoes) {
    auto table = make_device_logger(host_log(), "turntable", {2, 1h}, clock_);
    for (int i = 0; i < 5; ++i) {
        table->warn("link lost");
    }
    table.reset();
    const auto got = lines();
    ASSERT_EQ(got.size(), 3U);
    EXPECT_EQ(got[2].text, "suppressed 3 similar lines in 3600 s; the last: link lost");
}

TEST_F(DeviceLogTest, TooManyShapesShareOneLimit) {
    auto table = make_device_logger(host_log(), "turntable", {1, 1s}, clock_);
    // Shapes that differ in letters: the first 256 have a key each, the rest share one.
    std::vector<std::string> words;
    for (int i = 0; i < 300; ++i) {
        std::string w;
        for (int n = i; n >= 0; n = n / 26 - 1) {
            w += static_cast<char>('a' + n % 26);
        }
        words.push_back(w);
        table->warn("unknown reply {}", w);
    }
    clock_.advance(1s);
    table->flush();
    const auto got = lines();
    // 256 keys and the shared one pass a line each, then the shared one's summary of 43.
    ASSERT_EQ(got.size(), 258U);
    EXPECT_EQ(got.back().text,
              "suppressed 43 lines of other kinds in 1 s; the last: unknown "
              "reply " +
                  words.back());
}

TEST_F(DeviceLogTest, LinesFromManyThreadsAreEachCountedOnce) {
    auto table = make_device_logger(host_log(), "gyro", {3, 1s}, clock_);
    constexpr int kThreads = 4;
    constexpr int kEach = 500;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
        threads.emplace_back([&table, t] {
            for (int i = 0; i < kEach; ++i) {
                table->warn("frame lost on thread {} ({})", t, i);
            }
        });
    }
    for (auto& t : threads) {
        t.join();
    }
    table.reset();
    // 2000 lines in one window (the clock stands still): 3 pass, the summary counts 1997.
    const auto got = lines();
    ASSERT_EQ(got.size(), 4U);
    EXPECT_EQ(got[3].text.rfind("suppressed 1997 similar lines in 1 s; the last: frame lost", 0),
              0U)
        << got[3].text;
}

TEST_F(DeviceLogTest, TheHostLendsEachDeviceItsLogger) {
    HostContext host;
    host.clock = &clock_;
    host.log = host_log("bay-2");
    host.log_limit = {1, 1s};
    auto gyro = host.logger("gyro");
    EXPECT_EQ(gyro->name(), "bay-2.gyro");
    gyro->warn("frame lost");
    gyro->warn("frame lost");  // the host's limit: one line a second
    ASSERT_EQ(lines().size(), 1U);
    // A host without a log (a test's, or a check that connects nothing): lines go nowhere.
    EXPECT_TRUE(HostContext{}.logger("gyro")->sinks().empty());
}

}  // namespace
}  // namespace gyrocal::drivers
