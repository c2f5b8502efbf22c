// The plausibility of K (issue 23.6): a K the station's declarations make impossible is
// refused with the likely cause, not certified. The counts are made here the way a DAQ would
// send them, independently of the analysis.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "gyrocal/analysis/analyze.hpp"

namespace gyrocal::analysis {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const std::string kHeader =
    "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n";

// 7.1's six runs, 60° … 360°, with counts C(θ) given.
template <typename Counts>
std::string k_rows(Counts counts) {
    std::string rows;
    for (int i = 1; i <= 6; ++i) {
        const double theta = 60.0 * i;
        char line[128];
        std::snprintf(line, sizeof line, "K,1,60,up,%g,%d,%g,%.0f,\n", theta, 2 + i, theta,
                      counts(theta));
        rows += line;
    }
    return rows;
}

std::string refusal(const std::string& rows, const StationInputs& station) {
    try {
        (void)analyze(parse_raw_csv(kHeader + rows, "k.csv"), station);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "K was not refused";
    return {};
}

// A 16-bit counter at 2768 counts/° latched at zero z and at the reading, each modulo 2¹⁶,
// and unwrapped as a 32-bit one: the difference of the two 16-bit values, −65535 … 65535,
// is taken as the count (a 32-bit unwrapper sees no wrap in it).
double sixteen_bits_read_as_32(double theta) {
    const long long z = 12345;
    const long long truth = std::llround(2768.0 * theta);
    return static_cast<double>((z + truth) % 65536 - z);
}

TEST(Plausibility, ASixteenBitDaqDeclaredAs32BitIsRefusedNamingTheCounterWidth) {
    // 60°: 166080 counts; (12345 + 166080) mod 65536 = 47353, − 12345 = 35008, so K₁ =
    // 583.47 counts/°: nothing like 2768. Each run's count plus its lost wraps (2, 5, …) is
    // 2768·θ exactly, which names the counter width.
    EXPECT_DOUBLE_EQ(sixteen_bits_read_as_32(60.0), 35008.0);
    StationInputs station;
    station.counts_per_deg = 2768.0;
    station.counter_bits = 32;
    const std::string why = refusal(k_rows(sixteen_bits_read_as_32), station);
    EXPECT_THAT(why, HasSubstr("k.csv:2:"));
    EXPECT_THAT(why, HasSubstr("outside the station's gyro.counts_per_deg 2768 ± 10 %"));
    EXPECT_THAT(why, HasSubstr("the counter width: the counts are a 16-bit counter's, read as "
                               "a 32-bit one"));
    EXPECT_THAT(why, HasSubstr("counter_bits: 16"));
}

TEST(Plausibility, CountsAgainstTheTableNameTheAxisSign) {
    StationInputs station;
    station.counts_per_deg = 2768.0;
    const std::string why = refusal(k_rows([](double t) { return -2768.0 * t; }), station);
    EXPECT_THAT(why, HasSubstr("K = -2768.00 counts/°"));
    EXPECT_THAT(why, HasSubstr("the axis sign"));
    // Without a declared scale factor the sign alone refuses it.
    const std::string bare = refusal(k_rows([](double t) { return -2768.0 * t; }), {});
    EXPECT_THAT(bare, HasSubstr("is negative"));
    EXPECT_THAT(bare, HasSubstr("the axis sign"));
}

TEST(Plausibility, AKWithinTheToleranceIsKept) {
    // 2768 · 1.05 = 2906.4 counts/°: 5 % off, inside the default 10 %, kept; with a 1 %
    // tolerance it is refused, and no cause the data show is claimed.
    StationInputs station;
    station.counts_per_deg = 2768.0;
    const auto rows = k_rows([](double t) { return 2906.4 * t; });
    const AnalysisResult r = analyze(parse_raw_csv(kHeader + rows, "k.csv"), station);
    ASSERT_TRUE(r.k);
    EXPECT_NEAR(r.k->result.k, 2906.4, 1e-6);
    station.counts_per_deg_tolerance_percent = 1.0;
    const std::string why = refusal(rows, station);
    EXPECT_THAT(why, HasSubstr("± 1 %"));
    EXPECT_THAT(why, Not(HasSubstr("16-bit")));
}

TEST(Plausibility, WithoutANominalCountsBeyondTheCountersRangeAreRefused) {
    // A 16-bit counter counts at most ±2¹⁵ = 32768 in one move; 60° at 2768 counts/° is
    // 166080.
    StationInputs station;
    station.counter_bits = 16;
    const std::string why = refusal(k_rows([](double t) { return 2768.0 * t; }), station);
    EXPECT_THAT(why, HasSubstr("beyond the ±32768 a 16-bit counter"));
    EXPECT_THAT(why, HasSubstr("counter width"));
    // The same counts from a 32-bit counter are plausible.
    station.counter_bits = 32;
    EXPECT_NO_THROW((void)analyze(
        parse_raw_csv(kHeader + k_rows([](double t) { return 2768.0 * t; }), "k.csv"), station));
}

}  // namespace
}  // namespace gyrocal::analysis
