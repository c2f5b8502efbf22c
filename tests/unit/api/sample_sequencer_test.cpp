#include "gyrocal/api/protocol/sample_sequencer.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "gyrocal/api/gyro_daq.hpp"

namespace gyrocal::protocol {
namespace {

// The header's rule table, case by case, as a driver applies it: every wire number goes
// through one SampleSequencer; each accepted one is queued in one SampleQueue of `capacity`;
// at the end the queue is taken. Every expected figure is worked out by hand in the comment
// beside it (W = 2^bits, H = W/2, d = (wire - last accepted) mod W).

struct Taken {
    std::uint64_t sequence = 0;
    std::uint32_t lost_before = 0;
    bool operator==(const Taken&) const = default;
};

std::ostream& operator<<(std::ostream& os, const Taken& t) {
    return os << "{" << t.sequence << ", lost " << t.lost_before << "}";
}

struct Case {
    const char* name = "";
    int bits = 8;
    std::size_t capacity = kStreamQueueCapacity;  // of the stream queue
    std::vector<std::uint32_t> wire;              // as received
    const char* verdicts = "";     // one per wire number: A accepted, D duplicate, L late
    std::vector<Taken> taken;      // take() at the end, oldest first
    std::uint64_t lost = 0;        // what the driver adds to DeviceStats::frames_lost,
    std::uint64_t duplicates = 0;  // ::frames_duplicate
    std::uint64_t late = 0;        // and ::frames_late
};

std::ostream& operator<<(std::ostream& os, const Case& c) {
    return os << c.name;
}

const Case kCases[] = {
    // ---- CAN: 8 bits, W = 256, H = 128
    {.name = "can_in_order",
     .wire = {5, 6, 7, 8},
     .verdicts = "AAAA",
     .taken = {{5, 0}, {6, 0}, {7, 0}, {8, 0}}},
    // The second 11: d = 0, a repeat. (It used to count as uint8(11 - 12) = 255 lost.)
    {.name = "can_repeat_is_a_duplicate",
     .wire = {10, 11, 11, 12},
     .verdicts = "AADA",
     .taken = {{10, 0}, {11, 0}, {12, 0}},
     .duplicates = 1},
    // 11 -> 14: d = 3, so 12 and 13 are lost: lost_before 2.
    {.name = "can_gap",
     .wire = {10, 11, 14, 15},
     .verdicts = "AAAA",
     .taken = {{10, 0}, {11, 0}, {14, 2}, {15, 0}},
     .lost = 2},
    // 255 -> 0: d = (0 - 255) mod 256 = 1; the unwrapped sequence goes on to 256, 257.
    {.name = "can_wrap",
     .wire = {254, 255, 0, 1},
     .verdicts = "AAAA",
     .taken = {{254, 0}, {255, 0}, {256, 0}, {257, 0}}},
    // 253 -> 2: d = (2 - 253) mod 256 = 5: 254, 255, 0, 1 lost; sequence 253 + 5 = 258.
    {.name = "can_gap_across_the_wrap",
     .wire = {253, 2},
     .verdicts = "AA",
     .taken = {{253, 0}, {258, 4}},
     .lost = 4},
    // 21 -> 23: d = 2, 22 lost. Then 22 itself: d = (22 - 23) mod 256 = 255 >= H, late; it
    // stays lost. 24: d = 1 from 23.
    {.name = "can_reordered_frame_is_late_and_stays_lost",
     .wire = {20, 21, 23, 22, 24},
     .verdicts = "AAALA",
     .taken = {{20, 0}, {21, 0}, {23, 1}, {24, 0}},
     .lost = 1,
     .late = 1},
    // 1 -> 255: d = (255 - 1) mod 256 = 254 >= H: late (two behind), across the wrap.
    {.name = "can_late_across_the_wrap",
     .wire = {0, 1, 255, 2},
     .verdicts = "AALA",
     .taken = {{0, 0}, {1, 0}, {2, 0}},
     .late = 1},
    // 0 -> 127: d = 127 = H - 1, the largest gap: 126 lost. 127 -> 255: d = 128 = H, late.
    {.name = "can_largest_gap_and_half_the_window_is_late",
     .wire = {0, 127, 255},
     .verdicts = "AAL",
     .taken = {{0, 0}, {127, 126}},
     .lost = 126,
     .late = 1},
    // The limit: a jump of H or more from 0 (129, 130: d = 129, 130 >= H) is late until the
    // numbers come round: 0 is d = 0, a duplicate; 1 is d = 1, accepted as sequence 1.
    {.name = "can_jump_of_half_the_window_is_late_until_it_comes_round",
     .wire = {0, 129, 130, 0, 1},
     .verdicts = "ALLDA",
     .taken = {{0, 0}, {1, 0}},
     .duplicates = 1,
     .late = 2},
    // Bits above 8 are ignored: 0x1FF is 255, 0x200 is 0, d = 1.
    {.name = "can_bits_above_the_width_are_ignored",
     .wire = {0x1FF, 0x200},
     .verdicts = "AA",
     .taken = {{255, 0}, {256, 0}}},

    // ---- serial: 16 bits, W = 65536, H = 32768
    // The second 100: d = 0, a repeat. (It used to be delivered again, as sequence 101.)
    {.name = "serial_repeat_is_a_duplicate",
     .bits = 16,
     .wire = {100, 100, 101},
     .verdicts = "ADA",
     .taken = {{100, 0}, {101, 0}},
     .duplicates = 1},
    // 65535 -> 0: d = 1; the sequence goes on to 65536.
    {.name = "serial_wrap",
     .bits = 16,
     .wire = {65534, 65535, 0},
     .verdicts = "AAA",
     .taken = {{65534, 0}, {65535, 0}, {65536, 0}}},
    // 65530 -> 4: d = (4 - 65530) mod 65536 = 10: 9 lost; sequence 65530 + 10 = 65540.
    {.name = "serial_gap_across_the_wrap",
     .bits = 16,
     .wire = {65530, 4},
     .verdicts = "AA",
     .taken = {{65530, 0}, {65540, 9}},
     .lost = 9},
    // 500 -> 502: d = 2, 501 lost; 501 then: d = 65535 >= H, late; 503: d = 1 from 502.
    {.name = "serial_reordered_frame_is_late",
     .bits = 16,
     .wire = {500, 502, 501, 503},
     .verdicts = "AALA",
     .taken = {{500, 0}, {502, 1}, {503, 0}},
     .lost = 1,
     .late = 1},
    // 0 -> 32767: d = H - 1, 32766 lost. 32767 -> 0: d = 65536 - 32767 = 32769 >= H, late.
    {.name = "serial_largest_gap_then_late",
     .bits = 16,
     .wire = {0, 32767, 0},
     .verdicts = "AAL",
     .taken = {{0, 0}, {32767, 32766}},
     .lost = 32766,
     .late = 1},

    // ---- overflow of the stream queue
    // Capacity 3, five in order. Pushing 4 drops 1: 2 takes 0 + 1, lost_before 1. Pushing 5
    // drops 2: 3 takes 1 + 1, lost_before 2 (1 and 2 missing before it). Two lost.
    {.name = "overflow_drops_the_oldest_and_the_next_taken_says_so",
     .capacity = 3,
     .wire = {1, 2, 3, 4, 5},
     .verdicts = "AAAAA",
     .taken = {{3, 2}, {4, 0}, {5, 0}},
     .lost = 2},
    // Capacity 2. 1 -> 4: d = 3, lost_before 2. Pushing 5 drops 1: 4 has 2 + 1 = 3. Pushing 6
    // drops 4: 5 has 0 + 3 + 1 = 4 (1, 2, 3, 4 missing before it). Lost 2 (gap) + 2 (drops).
    {.name = "overflow_after_a_gap_carries_both",
     .capacity = 2,
     .wire = {1, 4, 5, 6},
     .verdicts = "AAAA",
     .taken = {{5, 4}, {6, 0}},
     .lost = 4},
    // Capacity 1, 16 bits. Pushing 8 drops 7: 8 has 1. The second 8 is a duplicate, never
    // queued. 8 -> 10: d = 2, lost_before 1; pushing it drops 8: 10 has 1 + 1 + 1 = 3 (7, 8,
    // 9 missing). Lost 1 (gap) + 2 (drops).
    {.name = "overflow_with_room_for_one",
     .bits = 16,
     .capacity = 1,
     .wire = {7, 8, 8, 10},
     .verdicts = "AADA",
     .taken = {{10, 3}},
     .lost = 3,
     .duplicates = 1},
};

class SampleSequencerRule : public ::testing::TestWithParam<Case> {};

TEST_P(SampleSequencerRule, GivesTheHandWorkedOutcome) {
    const Case& c = GetParam();
    ASSERT_EQ(c.wire.size(), std::string{c.verdicts}.size()) << "a verdict per wire number";
    SampleSequencer sequencer(c.bits);
    SampleQueue<drivers::GyroSample> queue(c.capacity);
    drivers::DeviceStats stats;
    std::string verdicts;
    for (const std::uint32_t w : c.wire) {
        const SequenceOutcome o = sequencer.next(w);
        count_in(stats, o);
        verdicts += o.verdict == SequenceVerdict::accepted    ? 'A'
                    : o.verdict == SequenceVerdict::duplicate ? 'D'
                                                              : 'L';
        if (o.verdict == SequenceVerdict::accepted) {
            drivers::GyroSample s;
            s.sequence = o.sequence;
            s.lost_before = o.lost_before;
            stats.frames_lost += queue.push(s);
        }
    }
    EXPECT_EQ(verdicts, c.verdicts);
    std::vector<Taken> taken;
    for (const auto& s : queue.take()) {
        taken.push_back({s.sequence, s.lost_before});
    }
    EXPECT_EQ(taken, c.taken);
    EXPECT_EQ(queue.size(), 0U);
    EXPECT_EQ(stats.frames_lost, c.lost);
    EXPECT_EQ(stats.frames_duplicate, c.duplicates);
    EXPECT_EQ(stats.frames_late, c.late);
}

INSTANTIATE_TEST_SUITE_P(Table, SampleSequencerRule, ::testing::ValuesIn(kCases),
                         [](const auto& test) { return std::string{test.param.name}; });

TEST(SampleSequencer, ResetStartsTheStreamAfresh) {
    SampleSequencer s(8);
    EXPECT_EQ(s.next(40).sequence, 40U);
    EXPECT_EQ(s.next(41).sequence, 41U);
    s.reset();
    // After a reset 10 is the "first" row, not d = (10 - 41) mod 256 = 225, late.
    EXPECT_EQ(s.next(10), (SequenceOutcome{SequenceVerdict::accepted, 10, 0}));
    EXPECT_EQ(s.next(10).verdict, SequenceVerdict::duplicate);
}

TEST(SampleSequencer, RefusesAWidthOutsideTwoToThirtyTwoBits) {
    EXPECT_THROW(SampleSequencer{1}, std::invalid_argument);
    EXPECT_THROW(SampleSequencer{33}, std::invalid_argument);
    EXPECT_EQ(SampleSequencer{32}.bits(), 32);
}

}  // namespace
}  // namespace gyrocal::protocol
