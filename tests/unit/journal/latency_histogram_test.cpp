// The journal's commit histogram (docs/console.md "Metrics":
// gyrocal_journal_commit_duration_seconds): its buckets, and that every committed write
// transaction, of any Journal, is counted once.

#include "gyrocal/journal/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::journal {
namespace {

using namespace std::chrono_literals;
using gyrocal::test::expect_ok;
using gyrocal::test::k_reading;
using gyrocal::test::make_session;
using gyrocal::test::open_ok;

TEST(LatencyHistogram, CountsEachObservationInTheFirstBucketAtOrAboveIt) {
    LatencyHistogram h;
    // Bounds (s): 0.0005 0.001 0.0025 0.005 0.01 0.025 0.05 0.1 0.25 0.5 1 2.5, then +Inf.
    h.observe(300us);   // <= 0.0005: bucket 0
    h.observe(500us);   // = 0.0005: `le`, so bucket 0 too
    h.observe(501us);   // (0.0005, 0.001]: bucket 1
    h.observe(3ms);     // (0.0025, 0.005]: bucket 3
    h.observe(2500ms);  // = 2.5: bucket 11
    h.observe(3s);      // above every bound: bucket 12 (+Inf)
    h.observe(-1ms);    // counts as 0: bucket 0
    const auto s = h.snapshot();
    const std::vector<std::uint64_t> expected{3, 1, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 1};
    EXPECT_EQ(std::vector<std::uint64_t>(s.counts.begin(), s.counts.end()), expected);
    EXPECT_EQ(s.count, 7u);
    // 0.0003 + 0.0005 + 0.000501 + 0.003 + 2.5 + 3 + 0 = 5.504301 s, summed in whole ns.
    EXPECT_DOUBLE_EQ(s.sum_s, 5.504301);
    EXPECT_EQ(s.upper_bounds_s.front(), 0.0005);
    EXPECT_EQ(s.upper_bounds_s[2], 0.0025);
    EXPECT_EQ(s.upper_bounds_s.back(), 2.5);
}

TEST(LatencyHistogram, LosesNoObservationAcrossThreads) {
    LatencyHistogram h;
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&h] {
            for (int i = 0; i < 10000; ++i) {
                h.observe(1ms);  // (0.0005, 0.001]: bucket 1
            }
        });
    }
    for (auto& t : threads) {
        t.join();
    }
    const auto s = h.snapshot();
    EXPECT_EQ(s.counts[1], 40000u);  // 4 threads × 10000
    EXPECT_EQ(s.count, 40000u);
    EXPECT_DOUBLE_EQ(s.sum_s, 40.0);  // 40000 × 1 ms
}

// Each of these is one transaction in journal.cpp: the schema made on first open, a session,
// a run begun, a reading; a duplicate reading is rolled back and not counted.
TEST(JournalCommitLatency, CountsEveryCommittedWriteOfEveryJournalInTheProcess) {
    test::TempDir dir;
    const auto before = commit_latency_histogram().snapshot().count;
    auto a = open_ok(dir.path() / "a.db");                           // +1: the schema
    expect_ok(a.create_session(make_session("s1")));                 // +1
    expect_ok(a.begin_run("s1", "K-1", 0));                          // +1
    expect_ok(a.commit_reading("s1", k_reading("K-1", 0)));          // +1
    EXPECT_FALSE(a.commit_reading("s1", k_reading("K-1", 0)).ok());  // duplicate: +0
    EXPECT_EQ(a.commit_latency().count, before + 4);

    // A second connection to the same file (as a session opens its own) adds to the same one.
    auto b = open_ok(dir.path() / "a.db");                   // schema there already: +0
    expect_ok(b.commit_reading("s1", k_reading("K-1", 1)));  // +1
    EXPECT_EQ(a.commit_latency().count, before + 5);
    EXPECT_EQ(b.commit_latency().count, before + 5);
    // Reads are no transactions of the histogram's.
    ASSERT_TRUE(b.readings("s1").ok());
    EXPECT_EQ(b.commit_latency().count, before + 5);
}

}  // namespace
}  // namespace gyrocal::journal
