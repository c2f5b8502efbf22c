// Whether a narrow counter followed by a stream could have wrapped unseen
// (procedures/runner/counter_follow.hpp; issue 16.2, issue 24 "stream gaps by sample time"), on
// hand-made samples. Round figures: the counter turns at 1000 counts/s and half its range is
// 500 counts, so any gap of 0.5 s or more could hide a wrap; the stream runs at 10 Hz.

#include "gyrocal/runner/counter_follow.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

namespace gyrocal::runner {
namespace {

using ::testing::HasSubstr;

constexpr double kRateHz = 10.0;
constexpr double kCountsPerS = 1000.0;
constexpr double kHalf = 500.0;

drivers::GyroSample at(std::uint64_t sequence, double received_s, std::uint32_t lost = 0) {
    drivers::GyroSample s;
    s.sequence = sequence;
    s.t = Clock::time_point{
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(received_s))};
    s.lost_before = lost;
    return s;
}

// Samples 0.1 s apart from `first`, sequences on from `seq`.
void regular(std::vector<drivers::GyroSample>& out, std::uint64_t seq, double first, int n) {
    for (int i = 0; i < n; ++i) {
        out.push_back(at(seq + static_cast<std::uint64_t>(i), first + 0.1 * i));
    }
}

TEST(CounterFollow, AStreamAtItsRateIsFollowed) {
    std::vector<drivers::GyroSample> s;
    regular(s, 0, 0.0, 30);
    EXPECT_FALSE(unseen_wrap(s, kRateHz, kCountsPerS, kHalf));
}

TEST(CounterFollow, ADaqThatStallsAndNumbersOnIsRefusedNamingTheGap) {
    // Samples 0–2 at 0, 0.1, 0.2 s; the DAQ stops sampling, resumes at 0.8 s with sample 3 and
    // goes on at its spacing. No sample is missing by its sequence, but in the 0.6 s between
    // samples 2 and 3 the counter turned by 600 counts, more than half its range.
    std::vector<drivers::GyroSample> s;
    regular(s, 0, 0.0, 3);
    regular(s, 3, 0.8, 5);
    const auto why = unseen_wrap(s, kRateHz, kCountsPerS, kHalf);
    ASSERT_TRUE(why);
    EXPECT_THAT(*why, HasSubstr("the stream stalled for 0.6 s between samples 2 and 3"));
    EXPECT_THAT(*why, HasSubstr("received at 0.2 s and 0.8 s station time"));
    EXPECT_THAT(*why, HasSubstr("turns by 600 counts"));
}

TEST(CounterFollow, AStallJustShortOfHalfTheRangeIsFollowedAndJustLongerIsNot) {
    // 0.49 s: 490 counts, below 500; 0.51 s: 510 counts.
    std::vector<drivers::GyroSample> short_stall{at(0, 0.0), at(1, 0.49), at(2, 0.59)};
    EXPECT_FALSE(unseen_wrap(short_stall, kRateHz, kCountsPerS, kHalf));
    std::vector<drivers::GyroSample> long_stall{at(0, 0.0), at(1, 0.51), at(2, 0.61)};
    EXPECT_TRUE(unseen_wrap(long_stall, kRateHz, kCountsPerS, kHalf));
}

TEST(CounterFollow, AHostThatReadsLateIsNoGapWhenTheBurstCarriesEverySample) {
    // The DAQ samples 0–9 at 0 … 0.9 s; the host reads nothing from 0.25 s and takes samples
    // 3–8 at once at 0.8 s. By receipt the gap from sample 2 (0.2 s) to sample 3 (0.8 s) is
    // 0.6 s, but the burst's six samples at the stream's spacing put sample 3 at 0.3 s at the
    // latest: every sample was taken, the counter seen every 0.1 s.
    std::vector<drivers::GyroSample> s;
    regular(s, 0, 0.0, 3);
    for (std::uint64_t seq = 3; seq <= 8; ++seq) {
        s.push_back(at(seq, 0.8));
    }
    s.push_back(at(9, 0.9));
    EXPECT_FALSE(unseen_wrap(s, kRateHz, kCountsPerS, kHalf));
}

TEST(CounterFollow, AHostThatReadsLateDoesNotHideAStallOfTheDaq) {
    // The DAQ samples 0–2 at 0 … 0.2 s and stalls; it resumes with 3 and 4, which the host
    // reads together at 0.9 s, then 5 at 1.0 s. The spacing puts 3 at 0.8 s at the latest:
    // 0.6 s after sample 2, 600 counts.
    std::vector<drivers::GyroSample> s;
    regular(s, 0, 0.0, 3);
    s.push_back(at(3, 0.9));
    s.push_back(at(4, 0.9));
    s.push_back(at(5, 1.0));
    const auto why = unseen_wrap(s, kRateHz, kCountsPerS, kHalf);
    ASSERT_TRUE(why);
    EXPECT_THAT(*why, HasSubstr("the stream stalled for 0.6 s between samples 2 and 3"));
}

TEST(CounterFollow, SamplesLostInARowAreRefusedByTheirCount) {
    // Five lost before sample 8: (5 + 1)/10 Hz = 0.6 s, 600 counts.
    std::vector<drivers::GyroSample> s;
    regular(s, 0, 0.0, 3);
    s.push_back(at(8, 0.3, 5));
    const auto why = unseen_wrap(s, kRateHz, kCountsPerS, kHalf);
    ASSERT_TRUE(why);
    EXPECT_THAT(*why, HasSubstr("5 stream samples lost in a row during the move, 0.6 s in which "
                                "it turns by 600 counts"));
}

}  // namespace
}  // namespace gyrocal::runner
