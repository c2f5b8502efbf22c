// The static records' chunks (issue 27 item 1): chained like readings, refused twice or outside
// a begun run, joined into gap-free segments, and static.csv from the longest.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "chain_fixtures.hpp"
#include "gyrocal/journal/journal.hpp"
#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::journal {
namespace {

using gyrocal::test::expect_ok;
using gyrocal::test::open_ok;
using namespace chain_test;

StaticChunkRecord chunk(std::int64_t segment, std::int64_t index, std::int64_t first,
                        std::vector<std::int64_t> counts) {
    StaticChunkRecord c;
    c.run_key = "r0";
    c.segment = segment;
    c.chunk = index;
    c.first_sample = first;
    c.rate_hz = 100.0;
    c.t0_s = 3600.0 + static_cast<double>(first) / 100.0;
    c.counts = std::move(counts);
    return c;
}

class StaticChunks : public ::testing::Test {
  protected:
    void SetUp() override {
        expect_ok(j_.create_session(make_session("s1")));
        expect_ok(j_.begin_run("s1", "r0", 0));
    }
    test::TempDir dir_;
    std::filesystem::path path_ = dir_.path() / "journal.db";
    Journal j_ = open_ok(path_);
};

TEST_F(StaticChunks, AreStoredAsGivenAndReadBackInOrder) {
    // Counts beyond 32 bits and negative, to see the blob's 8 little-endian bytes each.
    const std::vector<std::int64_t> a{0, -1, 5'000'000'000LL, -5'000'000'000LL};
    expect_ok(j_.commit_static_chunk("s1", chunk(0, 0, 0, a)));
    expect_ok(j_.commit_static_chunk("s1", chunk(0, 1, 4, {7, 8})));
    const auto got = j_.static_chunks("s1");
    ASSERT_TRUE(got.ok());
    ASSERT_EQ(got.value().size(), 2U);
    EXPECT_EQ(got.value()[0].counts, a);
    EXPECT_EQ(got.value()[1].counts, (std::vector<std::int64_t>{7, 8}));
    EXPECT_EQ(got.value()[1].first_sample, 4);
    // -1 is eight 0xFF bytes; 5e9 = 0x12A05F200, low byte first.
    EXPECT_EQ(query_text(path_,
                         "SELECT hex(substr(counts, 9, 16)) FROM static_chunks WHERE "
                         "chunk = 0"),
              "FFFFFFFFFFFFFFFF00F2052A01000000");
    EXPECT_EQ(query_text(path_, "SELECT samples FROM static_chunks WHERE chunk = 1"), "2");
}

TEST_F(StaticChunks, AreLinksOfTheChainAndAnAlteredOneIsNamed) {
    expect_ok(j_.commit_static_chunk("s1", chunk(0, 0, 0, {1, 2, 3})));
    expect_ok(j_.commit_static_chunk("s1", chunk(0, 1, 3, {4, 5, 6})));
    const auto ok = j_.verify("s1");
    ASSERT_TRUE(ok.ok());
    EXPECT_TRUE(ok.value().ok()) << ok.value().describe();
    EXPECT_EQ(ok.value().rows, 2);  // the two chunks; begin_run is linked at its commit
    // One sample changed behind the journal's back: the first count 1 becomes 9.
    tamper(path_,
           "UPDATE static_chunks SET counts = X'0900000000000000' || substr(counts, 9) "
           "WHERE chunk = 0");
    const auto bad = j_.verify("s1");
    ASSERT_TRUE(bad.ok());
    ASSERT_FALSE(bad.value().ok());
    EXPECT_EQ(bad.value().first_bad->table, "static_chunks");
    EXPECT_EQ(bad.value().first_bad->problem, ChainReport::Problem::altered);
}

TEST_F(StaticChunks, AreRefusedTwiceAndOutsideABegunRun) {
    expect_ok(j_.commit_static_chunk("s1", chunk(0, 0, 0, {1})));
    EXPECT_FALSE(j_.commit_static_chunk("s1", chunk(0, 0, 0, {1})).ok());
    auto other = chunk(0, 1, 1, {2});
    other.run_key = "never-begun";
    EXPECT_FALSE(j_.commit_static_chunk("s1", other).ok());
    expect_ok(j_.commit_run("s1", "r0"));
    EXPECT_FALSE(j_.commit_static_chunk("s1", chunk(0, 1, 1, {2})).ok());
    EXPECT_FALSE(j_.commit_static_chunk("s1", chunk(0, 1, 1, {})).ok());
}

TEST(StaticSegments, JoinChunkByChunkAndTheLongestIsStaticCsv) {
    const std::vector<StaticChunkRecord> chunks{chunk(0, 0, 0, {0, 1}), chunk(0, 1, 2, {1}),
                                                chunk(1, 0, 0, {0, 0, 1, 2})};
    const auto segments = join_static_chunks(chunks);
    ASSERT_TRUE(segments.ok());
    ASSERT_EQ(segments.value().size(), 2U);
    EXPECT_EQ(segments.value()[0].counts, (std::vector<std::int64_t>{0, 1, 1}));
    const auto longest = longest_segment(segments.value());
    ASSERT_TRUE(longest.has_value());
    EXPECT_EQ(longest->segment, 1);
    // t_s = i / 100 Hz from the segment's start.
    EXPECT_EQ(static_csv(*longest), "t_s,gyro_counts\n0,0\n0.01,0\n0.02,1\n0.03,2\n");
    EXPECT_FALSE(longest_segment(segments.value(), 1).has_value());
    // Pages (the results verb's static_from): the header with row 0 only, so pages joined in
    // order are the file; a page past the end is empty.
    EXPECT_EQ(static_csv(*longest, 0, 3), "t_s,gyro_counts\n0,0\n0.01,0\n0.02,1\n");
    EXPECT_EQ(static_csv(*longest, 3, 3), "0.03,2\n");
    EXPECT_EQ(static_csv(*longest, 4, 3), "");
    EXPECT_EQ(static_csv(*longest, 9, 3), "");
}

TEST(StaticSegments, AChunkThatDoesNotStartWhereTheLastEndedIsRefused) {
    EXPECT_FALSE(join_static_chunks({chunk(0, 0, 0, {0, 1}), chunk(0, 1, 3, {1})}).ok());
    EXPECT_FALSE(join_static_chunks({chunk(0, 0, 5, {0})}).ok());
}

}  // namespace
}  // namespace gyrocal::journal
