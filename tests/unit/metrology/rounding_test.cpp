// Unit tests for gyrocal/metrology/rounding.hpp: SPEC Appendix A rounding Decision (JJF 1059.1
// §5.3.8: at most two significant digits, rounded up; a model bound rounded up to 0.01″).

#include "gyrocal/metrology/rounding.hpp"

#include <gtest/gtest.h>

namespace {

using gyrocal::metrology::last_digit_quantum;
using gyrocal::metrology::round_up_significant;
using gyrocal::metrology::round_up_to;

// Results are decimal grid values (0.15, 0.30, …) which binary can only approximate; 1e-12 is
// ~1e4 ulp of these magnitudes (absorbing e.g. 15 × 0.01 = 0.15000000000000002) and still 1e9
// times smaller than one quantum of the grid, so a step up or down by a digit always fails.
constexpr double kTol = 1e-12;

TEST(Rounding, AppendixACombinedUncertaintyRoundsUp) {
    // Appendix A: u_c = 0.14514″ → two significant digits, rounded up: 0.14|514 → 0.15
    // (nearest rounding would give 0.15 as well; see the next case for the difference).
    EXPECT_NEAR(round_up_significant(0.14514), 0.15, kTol);
    // U = 0.29029″ → 0.29|029 → 0.30 (nearest rounding would give 0.29: "只进不舍").
    EXPECT_NEAR(round_up_significant(0.29029), 0.30, kTol);
}

TEST(Rounding, ValueOnTheGridIsKept) {
    // 0.09 has two significant digits (9, and the implied 0 of 0.090): it stays 0.09.
    EXPECT_NEAR(round_up_significant(0.09), 0.09, kTol);
    // 0.3 × 0.3 (Appendix A's u(r) = 0.09″ arrives computed); it must not become 0.091.
    const double three_tenths = 0.3;
    EXPECT_NEAR(round_up_significant(three_tenths * three_tenths), 0.09, kTol);
    // 0.1 × 0.9 = 0.09000000000000001 in binary (one ulp above the double nearest 0.09):
    // binary noise, not a significant excess; header: within 1e-9 relative it is kept.
    const double tenth = 0.1;
    EXPECT_NEAR(round_up_significant(tenth * 0.9), 0.09, kTol);
    // Header's example: 0.1 + 0.2 = 0.30000000000000004 → 0.30.
    EXPECT_NEAR(round_up_significant(tenth + 0.2), 0.30, kTol);
    // 1.2 is on the two-digit grid.
    EXPECT_NEAR(round_up_significant(1.2), 1.2, kTol);
}

TEST(Rounding, SmallExcessIsRoundedUp) {
    // 0.0901: two significant digits are 9, 0 (quantum 0.001): 0.090|1 → 0.091.
    EXPECT_NEAR(round_up_significant(0.0901), 0.091, kTol);
    // 12.01: quantum 1: 12|.01 → 13.
    EXPECT_NEAR(round_up_significant(12.01), 13.0, kTol);
    // 0.0785 (the A.4.2 tilt bound): 0.078|5 → 0.079.
    EXPECT_NEAR(round_up_significant(0.0785), 0.079, kTol);
}

TEST(Rounding, CarryIntoTheNextDecade) {
    // 0.0999 → 0.099|9 → 0.100 = 0.10; 99.1 → 99|.1 → 100; 9.91 → 9.9|1 → 10.
    EXPECT_NEAR(round_up_significant(0.0999), 0.10, kTol);
    EXPECT_NEAR(round_up_significant(99.1), 100.0, 1e-10);
    EXPECT_NEAR(round_up_significant(9.91), 10.0, kTol);
}

TEST(Rounding, OtherDigitCounts) {
    // digits = 1: 0.14514 → 0.1|4514 → 0.2; digits = 3: 0.145|14 → 0.146.
    EXPECT_NEAR(round_up_significant(0.14514, 1), 0.2, kTol);
    EXPECT_NEAR(round_up_significant(0.14514, 3), 0.146, kTol);
}

TEST(Rounding, ZeroStaysZero) {
    EXPECT_EQ(round_up_significant(0.0), 0.0);
    EXPECT_EQ(round_up_to(0.0, 0.01), 0.0);
}

TEST(Rounding, RoundUpToQuantum) {
    // Appendix A Decision: the tilt bound 0.0785″ rounded up to 0.01″: 0.07|85 → 0.08.
    EXPECT_NEAR(round_up_to(0.0785, 0.01), 0.08, kTol);
    // Already a multiple: 0.08 → 0.08 (8 × 0.01 within noise).
    EXPECT_NEAR(round_up_to(0.08, 0.01), 0.08, kTol);
    // 0.0801 → 0.09 (any excess above noise goes up).
    EXPECT_NEAR(round_up_to(0.0801, 0.01), 0.09, kTol);
    // 0.05 quantum: 0.21 → 0.25; 0.2 (4 × 0.05) stays.
    EXPECT_NEAR(round_up_to(0.21, 0.05), 0.25, kTol);
    EXPECT_NEAR(round_up_to(0.2, 0.05), 0.2, kTol);
    // A value below one quantum rounds up to one quantum: 0.003 → 0.01.
    EXPECT_NEAR(round_up_to(0.003, 0.01), 0.01, kTol);
}

TEST(Rounding, LastDigitQuantum) {
    // 0.30 to two significant digits: digits 3, 0 → last in the hundredths: 0.01.
    EXPECT_NEAR(last_digit_quantum(0.30), 0.01, kTol);
    // 1.2: digits 1, 2 → tenths: 0.1.
    EXPECT_NEAR(last_digit_quantum(1.2), 0.1, kTol);
    // 15: digits 1, 5 → units: 1.
    EXPECT_NEAR(last_digit_quantum(15.0), 1.0, kTol);
    // 0.15 (Appendix A u_c): hundredths 0.01; 0.091: thousandths 0.001; 150: tens 10.
    EXPECT_NEAR(last_digit_quantum(0.15), 0.01, kTol);
    EXPECT_NEAR(last_digit_quantum(0.091), 0.001, kTol);
    EXPECT_NEAR(last_digit_quantum(150.0), 10.0, 1e-10);
    // One digit: 0.3 → 0.1.
    EXPECT_NEAR(last_digit_quantum(0.3, 1), 0.1, kTol);
}

}  // namespace
