// The text exposition format 0.0.4 writer: escapes, numbers, histograms and the naming rules,
// each expected text worked out by hand from the format's description.

#include "gyrocal/metrics/exposition.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "gyrocal/journal/latency_histogram.hpp"

namespace gyrocal::metrics {
namespace {

using namespace std::chrono_literals;

TEST(EscapeLabelValue, EscapesBackslashQuoteAndNewlineOnly) {
    // a \ b " c ⏎ d  →  a \\ b \" c \n d; a tab and a carriage return stay as they are.
    EXPECT_EQ(escape_label_value("a\\b\"c\nd"), "a\\\\b\\\"c\\nd");
    EXPECT_EQ(escape_label_value("\t\r"), "\t\r");
    EXPECT_EQ(escape_label_value(""), "");
    // `\n` typed as two characters is a backslash and an n: the backslash is doubled.
    EXPECT_EQ(escape_label_value("\\n"), "\\\\n");
}

TEST(EscapeLabelValue, KeepsUtf8AndReplacesWhatIsNot) {
    EXPECT_EQ(escape_label_value("转台 Ω"), "转台 Ω");
    const std::string fffd = "\xEF\xBF\xBD";
    EXPECT_EQ(escape_label_value("a\xFF"
                                 "b"),
              "a" + fffd + "b");                                                   // no lead byte
    EXPECT_EQ(escape_label_value("\xC0\xAF"), fffd + fffd);                        // overlong '/'
    EXPECT_EQ(escape_label_value("\xED\xA0\x80"), fffd + fffd + fffd);             // a surrogate
    EXPECT_EQ(escape_label_value("\xE8\xBD"), fffd + fffd);                        // cut short
    EXPECT_EQ(escape_label_value("\xF4\x90\x80\x80"), fffd + fffd + fffd + fffd);  // > U+10FFFF
    EXPECT_EQ(escape_label_value("\xF0\x9F\x98\x80"), "\xF0\x9F\x98\x80");  // U+1F600 is fine
}

TEST(EscapeHelp, EscapesBackslashAndNewlineButNotQuotes) {
    EXPECT_EQ(escape_help("say \"hi\"\\\nbye"), "say \"hi\"\\\\\\nbye");
}

TEST(FormatValue, SpellsNumbersAsTheFormatReadsThem) {
    EXPECT_EQ(format_value(std::numeric_limits<double>::quiet_NaN()), "NaN");
    EXPECT_EQ(format_value(std::numeric_limits<double>::infinity()), "+Inf");
    EXPECT_EQ(format_value(-std::numeric_limits<double>::infinity()), "-Inf");
    EXPECT_EQ(format_value(0.0), "0");
    EXPECT_EQ(format_value(-0.0), "0");
    EXPECT_EQ(format_value(3.0), "3");
    EXPECT_EQ(format_value(-42.0), "-42");
    EXPECT_EQ(format_value(1767607200.0), "1767607200");
    EXPECT_EQ(format_value(0.0005), "0.0005");
    EXPECT_EQ(format_value(2.5), "2.5");
    EXPECT_EQ(format_value(0.1), "0.1");
    EXPECT_EQ(format_value(20.25), "20.25");
    EXPECT_EQ(format_value(1e-7), "1e-07");
    EXPECT_EQ(format_value(1e21), "1e+21");
    EXPECT_EQ(format_value(1e15), "1000000000000000");  // 1e15 itself: fixed, no fraction
}

TEST(ExpositionWriter, WritesHelpTypeAndSamples) {
    ExpositionWriter w;
    w.family("gyrocal_things_total", MetricType::counter, "Things.\nCounted.");
    EXPECT_TRUE(w.sample({{"name", "x\"y"}, {"role", "a\\b"}}, 3));
    EXPECT_TRUE(w.sample({}, 0.5));
    w.family("gyrocal_level_celsius", MetricType::gauge, "A level.");
    EXPECT_TRUE(w.sample({{"station", "s\n1"}}, std::numeric_limits<double>::quiet_NaN()));
    EXPECT_EQ(w.text(),
              "# HELP gyrocal_things_total Things.\\nCounted.\n"
              "# TYPE gyrocal_things_total counter\n"
              "gyrocal_things_total{name=\"x\\\"y\",role=\"a\\\\b\"} 3\n"
              "gyrocal_things_total 0.5\n"
              "# HELP gyrocal_level_celsius A level.\n"
              "# TYPE gyrocal_level_celsius gauge\n"
              "gyrocal_level_celsius{station=\"s\\n1\"} NaN\n");
}

TEST(ExpositionWriter, SkipsASeriesAlreadyWrittenInTheFamily) {
    ExpositionWriter w;
    w.family("gyrocal_up", MetricType::gauge, "Up.");
    EXPECT_TRUE(w.sample({{"a", "1"}}, 1));
    EXPECT_FALSE(w.sample({{"a", "1"}}, 0));
    EXPECT_TRUE(w.sample({{"a", "2"}}, 0));
    EXPECT_EQ(w.text(),
              "# HELP gyrocal_up Up.\n# TYPE gyrocal_up gauge\n"
              "gyrocal_up{a=\"1\"} 1\ngyrocal_up{a=\"2\"} 0\n");
}

TEST(ExpositionWriter, RefusesNamesAgainstTheRules) {
    ExpositionWriter w;
    EXPECT_THROW(w.sample({}, 1), std::invalid_argument);                        // no family yet
    EXPECT_THROW(w.family("up", MetricType::gauge, ""), std::invalid_argument);  // no prefix
    EXPECT_THROW(w.family("gyrocal_", MetricType::gauge, ""), std::invalid_argument);
    EXPECT_THROW(w.family("gyrocal_Up", MetricType::gauge, ""), std::invalid_argument);
    EXPECT_THROW(w.family("gyrocal_requests", MetricType::counter, ""), std::invalid_argument);
    EXPECT_THROW(w.family("gyrocal_level_total", MetricType::gauge, ""), std::invalid_argument);
    w.family("gyrocal_wait_seconds", MetricType::histogram, "");
    EXPECT_THROW(w.sample({}, 1), std::invalid_argument);  // a plain sample in a histogram
    const std::array<double, 1> bounds{1.0};
    const std::array<std::uint64_t, 2> counts{0, 0};
    EXPECT_THROW(w.histogram({{"le", "1"}}, bounds, counts, 0), std::invalid_argument);
    EXPECT_THROW(w.histogram({{"0a", "x"}}, bounds, counts, 0), std::invalid_argument);
    EXPECT_THROW(w.histogram({{"__a", "x"}}, bounds, counts, 0), std::invalid_argument);
    EXPECT_THROW(w.histogram({{"a", "x"}, {"a", "y"}}, bounds, counts, 0), std::invalid_argument);
    const std::array<std::uint64_t, 1> too_few{0};
    EXPECT_THROW(w.histogram({}, bounds, too_few, 0), std::invalid_argument);
    // A family once; a histogram's sample names are its own.
    EXPECT_THROW(w.family("gyrocal_wait_seconds", MetricType::gauge, ""), std::invalid_argument);
    EXPECT_THROW(w.family("gyrocal_wait_seconds_count", MetricType::gauge, ""),
                 std::invalid_argument);
    w.family("gyrocal_up", MetricType::gauge, "");
    EXPECT_THROW(w.histogram({}, bounds, counts, 0), std::invalid_argument);  // not a histogram
}

TEST(ExpositionWriter, WritesAHistogramsBucketsCumulative) {
    // Observations (s): 0.0003, 0.0005, 0.0007, 0.003, 0.003, 0.2, 3.
    // Per bucket: le 0.0005: 0.0003 0.0005 → 2; (0.0005, 0.001]: 0.0007 → 1; (0.0025, 0.005]:
    // 0.003 ×2 → 2; (0.1, 0.25]: 0.2 → 1; above 2.5: 3 → 1. Cumulative at each le:
    // 0.0005 2, 0.001 3, 0.0025 3, 0.005 5, 0.01 5, 0.025 5, 0.05 5, 0.1 5, 0.25 6, 0.5 6,
    // 1 6, 2.5 6, +Inf 7. Sum 0.0003 + 0.0005 + 0.0007 + 0.006 + 0.2 + 3 = 3.2075.
    journal::LatencyHistogram h;
    for (const auto d : {300us, 500us, 700us, 3000us, 3000us, 200000us, 3000000us}) {
        h.observe(d);
    }
    const auto s = h.snapshot();
    ExpositionWriter w;
    w.family("gyrocal_journal_commit_duration_seconds", MetricType::histogram, "Commits.");
    EXPECT_TRUE(w.histogram({{"db", "main"}}, s.upper_bounds_s, s.counts, s.sum_s));
    const std::string b = "gyrocal_journal_commit_duration_seconds_bucket{db=\"main\",le=";
    EXPECT_EQ(w.text(),
              "# HELP gyrocal_journal_commit_duration_seconds Commits.\n"
              "# TYPE gyrocal_journal_commit_duration_seconds histogram\n" +
                  b + "\"0.0005\"} 2\n" + b + "\"0.001\"} 3\n" + b + "\"0.0025\"} 3\n" + b +
                  "\"0.005\"} 5\n" + b + "\"0.01\"} 5\n" + b + "\"0.025\"} 5\n" + b +
                  "\"0.05\"} 5\n" + b + "\"0.1\"} 5\n" + b + "\"0.25\"} 6\n" + b + "\"0.5\"} 6\n" +
                  b + "\"1\"} 6\n" + b + "\"2.5\"} 6\n" + b +
                  "\"+Inf\"} 7\n"
                  "gyrocal_journal_commit_duration_seconds_sum{db=\"main\"} 3.2075\n"
                  "gyrocal_journal_commit_duration_seconds_count{db=\"main\"} 7\n");
}

}  // namespace
}  // namespace gyrocal::metrics
