// `gyrocal allan` end to end, in-process (issue 27.3): a static.csv written here from a record
// with known noise terms in, the issue's JSON shape and the table out; bad input refused at
// FILE:LINE:COL with exit 2 and nothing on stdout.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cli_outcome.hpp"
#include "gyrocal/cli/cli.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using json = nlohmann::json;
using test::gyrocal;
using test::Outcome;

constexpr double kCountsPerDeg = 2768.0;

// static.csv of a gyro at rest, 1 Hz: white rate noise N (°/√h) and a random walk of the rate
// K (°/h/√h), each interval the exact integral of the continuous process (as allan_test.cpp
// makes them), plus the Earth's 15 °/h. Returns the angles (°) too.
std::string static_csv(std::size_t n, double arw, double rrw, std::vector<double>& angles) {
    std::mt19937_64 rng{21};
    std::normal_distribution<double> z;
    const double white = arw / 60.0, walk = rrw / 216000.0;
    std::string text = "t_s,gyro_counts\n";
    text.reserve(n * 28);
    double rate = 15.0 / 3600.0, angle = 0.0;
    char line[64];
    angles.clear();
    for (std::size_t i = 0; i < n; ++i) {
        angles.push_back(angle);
        std::snprintf(line, sizeof line, "%zu,%.17g\n", i, angle * kCountsPerDeg);
        text += line;
        const double z1 = z(rng), z2 = z(rng);
        angle += rate + white * z(rng) + walk * (0.5 * z1 + z2 / std::sqrt(12.0));
        rate += walk * z1;
    }
    return text;
}

// σ(τ = m s) straight from the issue's formula, °/h.
double adev(const std::vector<double>& x, std::size_t m) {
    double s = 0.0;
    for (std::size_t i = 0; i + 2 * m < x.size(); ++i) {
        const double d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        s += d * d;
    }
    const double tau = static_cast<double>(m);
    return std::sqrt(s / (2.0 * tau * tau * static_cast<double>(x.size() - 2 * m))) * 3600.0;
}

TEST(AllanCommand, JsonHasTheIssuesShapeAndRecoversNAndK) {
    // N = 0.05 °/√h and K = 5 °/h/√h cross at τ = √3 N/K = 0.0173 h = 62 s: 10⁶ samples hold
    // six octaves of each line.
    constexpr std::size_t kN = 1'000'000;
    std::vector<double> x;
    const test::TempDir dir;
    const auto file = dir.write("static.csv", static_csv(kN, 0.05, 5.0, x));
    const Outcome o = gyrocal({"allan", file.string(), "--counts-per-deg", "2768", "--json"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const json j = json::parse(o.out);
    const std::vector<std::string> keys = {
        "tau_s", "adev_deg_h", "ci68_low_deg_h", "ci68_high_deg_h", "n_terms", "noise", "noise_u"};
    std::vector<std::string> got;
    for (const auto& [k, v] : j.items()) {
        got.push_back(k);
    }
    EXPECT_THAT(got, ::testing::UnorderedElementsAreArray(keys));
    // m = 1 … 2¹⁸: 2·2¹⁸ = 524288 ≤ N − 1 < 2·2¹⁹.
    ASSERT_EQ(j["tau_s"].size(), 19U);
    for (std::size_t k = 0; k < 19; ++k) {
        const std::size_t m = std::size_t{1} << k;
        EXPECT_EQ(j["tau_s"][k].get<double>(), static_cast<double>(m));
        EXPECT_EQ(j["n_terms"][k].get<std::size_t>(), kN - 2 * m);
        EXPECT_EQ(j["adev_deg_h"].size(), 19U);
        if (k % 6 == 0) {  // an O(N) direct sum each; four of them suffice here
            const double direct = adev(x, m);
            EXPECT_NEAR(j["adev_deg_h"][k].get<double>(), direct, 1e-9 * direct) << m;
        }
        EXPECT_LT(j["ci68_low_deg_h"][k].get<double>(), j["adev_deg_h"][k].get<double>());
        EXPECT_GT(j["ci68_high_deg_h"][k].get<double>(), j["adev_deg_h"][k].get<double>());
    }
    const json& noise = j["noise"];
    EXPECT_NEAR(noise["arw_deg_sqrt_h"].get<double>(), 0.05, 0.05 * 0.05);
    EXPECT_NEAR(noise["rrw_deg_h_sqrt_h"].get<double>(), 5.0, 0.05 * 5.0);
    EXPECT_TRUE(noise["quantization_arcsec"].is_null());
    EXPECT_TRUE(noise["bias_instability_deg_h"].is_null());
    EXPECT_TRUE(noise["rate_ramp_deg_h2"].is_null());
    EXPECT_GT(j["noise_u"]["arw_deg_sqrt_h"].get<double>(), 0.0);
    EXPECT_TRUE(j["noise_u"]["bias_instability_deg_h"].is_null());

    // The table: every τ and the coefficients, "not resolved" where absent.
    const Outcome t = gyrocal({"allan", file.string(), "--counts-per-deg", "2768"});
    ASSERT_EQ(t.code, kExitOk) << t.err;
    EXPECT_THAT(t.out, HasSubstr("supplementary, outside the specification"));
    EXPECT_THAT(t.out, HasSubstr("N  angle random walk"));
    EXPECT_THAT(t.out, HasSubstr("B  bias instability          not resolved"));
    EXPECT_THAT(t.out, HasSubstr("262144"));  // the last τ
}

TEST(AllanCommand, RefusesBadInputAtItsLine) {
    const test::TempDir dir;
    const auto expect_refused = [&](const std::string& text, const std::string& where) {
        const auto file = dir.write("bad.csv", text);
        const Outcome o = gyrocal({"allan", file.string(), "--counts-per-deg", "2768"});
        EXPECT_EQ(o.code, kExitBadInput) << text;
        EXPECT_TRUE(o.out.empty());
        EXPECT_THAT(o.err, StartsWith("error: " + file.string() + ":" + where)) << o.err;
    };
    expect_refused("t_s,gyro_counts\n0,0\n1,1\n3,2\n4,3\n", "4:1: t_s: a gap in t");
    expect_refused("t_s,gyro_counts\n0,0\n1,1\n2.5,2\n", "4:1: t_s: the interval is not constant");
    expect_refused("t_s,gyro_counts\n0,0\n1,1\n", "3:1: fewer than 3 samples");
    expect_refused("t_s,gyro_counts\n0,0\n1,NaN\n2,2\n", "3:3: gyro_counts: expected a finite");
    expect_refused("time,counts\n0,0\n1,1\n2,2\n", "1:1: header");
}

TEST(AllanCommand, NeedsTheCountsPerDegree) {
    const test::TempDir dir;
    const auto file = dir.write("s.csv", "t_s,gyro_counts\n0,0\n1,1\n2,3\n");
    Outcome o = gyrocal({"allan", file.string()});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("needs --counts-per-deg K or --station S"));
    // A station without gyro.counts_per_deg cannot give it.
    const auto station = dir.write("st.yaml", "station:\n  name: bay\n");
    o = gyrocal({"allan", file.string(), "--station", station.string()});
    EXPECT_EQ(o.code, kExitBadInput) << o.err;
    EXPECT_THAT(o.err, HasSubstr("gives no gyro.counts_per_deg"));
    const auto with_k =
        dir.write("k.yaml", "station:\n  name: bay\ngyro:\n  counts_per_deg: 2768\n");
    o = gyrocal({"allan", file.string(), "--station", with_k.string(), "--json"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    // One τ: (3 − 2·1 + 0)/2768 ° over τ = 1 s: σ = 3600/(2768·√2) °/h.
    EXPECT_NEAR(json::parse(o.out)["adev_deg_h"][0].get<double>(),
                3600.0 / (2768.0 * std::sqrt(2.0)), 1e-12);
    // Both is a usage error.
    o = gyrocal({"allan", file.string(), "--station", with_k.string(), "--counts-per-deg", "1"});
    EXPECT_EQ(o.code, kExitBadInput);
}

}  // namespace
}  // namespace gyrocal::cli
