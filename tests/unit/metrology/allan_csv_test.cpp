// Issue 27: static.csv into a StaticRecord, and the refusals at FILE:LINE:COL.

#include <gtest/gtest.h>

#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/metrology/allan.hpp"

namespace gyrocal::metrology {
namespace {

// The one diagnostic a bad file gives, as "file:line:col: field: message".
std::string refusal(const std::string& text) {
    try {
        parse_static_csv(text, "s.csv", 2768.0);
    } catch (const InputError& e) {
        EXPECT_EQ(e.diagnostics().size(), 1u) << e.what();
        return e.diagnostics().front().describe();
    }
    return "accepted";
}

TEST(StaticCsv, ReadsTheCountsAndTheMeanInterval) {
    const auto r =
        parse_static_csv("t_s,gyro_counts\n0,10\n0.01,12\n0.02,15\r\n0.03, 19\n", "s.csv", 2768.0);
    ASSERT_EQ(r.counts.size(), 4u);
    EXPECT_EQ(r.counts[3], 19.0);
    EXPECT_NEAR(r.tau0_s, 0.01, 1e-15);  // (0.03 − 0) / 3
    EXPECT_EQ(r.counts_per_deg, 2768.0);
}

TEST(StaticCsv, RefusesEachBadInputAtItsLineAndColumn) {
    EXPECT_EQ(refusal("t,counts\n0,1\n1,2\n2,3\n"),
              "s.csv:1:1: header: expected the header 't_s,gyro_counts', got 't,counts'");
    // A gap: 0.04 after 0.02 is one sample missing.
    EXPECT_NE(refusal("t_s,gyro_counts\n0,1\n0.01,2\n0.02,3\n0.04,5\n")
                  .find("s.csv:5:1: t_s: a gap in t"),
              std::string::npos);
    EXPECT_NE(refusal("t_s,gyro_counts\n0,1\n0.01,2\n0.022,3\n")
                  .find("s.csv:4:1: t_s: the interval is not constant"),
              std::string::npos);
    EXPECT_NE(refusal("t_s,gyro_counts\n0,1\n0,2\n").find("s.csv:3:1: t_s: t does not increase"),
              std::string::npos);
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1,2\n"),
              "s.csv:3:1: fewer than 3 samples (2): no Allan deviation");
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1,nan\n2,3\n"),
              "s.csv:3:3: gyro_counts: expected a finite number, got 'nan'");
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1,2,3\n2,3\n"),
              "s.csv:3:1: expected 2 cells (t_s,gyro_counts)");
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n\n2,3\n"), "s.csv:3:1: empty row");
    EXPECT_EQ(refusal(""), "s.csv:1:1: header: empty file: expected the header 't_s,gyro_counts'");
    // The bounds: a time beyond 31 years, counts beyond 2⁵³'s whole counts, an interval a DAQ
    // cannot sample at (and whose τ² underflows).
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1,2\n2e9,3\n"),
              "s.csv:4:1: t_s: value 2e9 beyond ±1e9");
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1,1e16\n2,3\n"),
              "s.csv:3:3: gyro_counts: value 1e16 beyond ±9e15");
    EXPECT_EQ(refusal("t_s,gyro_counts\n0,1\n1e-12,2\n2e-12,3\n"),
              "s.csv:3:1: t_s: an interval below 1 ns (1e-12)");
}

}  // namespace
}  // namespace gyrocal::metrology
