// The environment history file (issue 24 item 5): its lines, its bound and its reload.
#include "gyrocal/preflight/history.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace gyrocal::preflight {
namespace {

TEST(PreflightHistory, ParseSkipsTornAndOutOfOrderLines) {
    const auto s =
        parse_history("100.000 20.000 45.0\n160.000 20.100 45.5\n120.000 21.0 40\n220.0 20.2\n");
    ASSERT_EQ(s.size(), 2U);
    EXPECT_EQ(s[1], (EnvironmentSample{160.0, 20.1, 45.5}));
    EXPECT_EQ(format_sample({1798675200.0, 20.0314, 45.24}), "1798675200.000 20.031 45.2\n");
}

TEST(PreflightHistory, BoundedAndReloaded) {
    const auto dir =
        std::filesystem::temp_directory_path() / ("gyrocal-history-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    const auto file = dir / "sim.history";
    std::string why;
    {
        // Keep 10 min of one a minute: at most 2 × 10 + 2 = 22 lines before a rewrite.
        EnvironmentHistory h(file, 600.0, 60.0);
        ASSERT_TRUE(h.load(why)) << why;
        for (int i = 0; i < 100; ++i) {
            ASSERT_TRUE(h.append({60.0 * i, 20.0 + 0.001 * i, 45.0}, why)) << why;
        }
        // Now 5940 s: the samples since 5340 s, 11 of them (89 … 99).
        const auto recent = h.recent(5940.0);
        ASSERT_EQ(recent.size(), 11U);
        EXPECT_DOUBLE_EQ(recent.front().unix_s, 5340.0);
    }
    std::ifstream in(file);
    std::size_t lines = 0;
    for (std::string l; std::getline(in, l);) {
        ++lines;
    }
    EXPECT_LE(lines, 22U);
    EnvironmentHistory again(file, 600.0, 60.0);
    ASSERT_TRUE(again.load(why)) << why;
    const auto reloaded = again.recent(5940.0);
    ASSERT_EQ(reloaded.size(), 11U);
    EXPECT_DOUBLE_EQ(reloaded.back().temperature_c, 20.099);
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace gyrocal::preflight
