#include "gyrocal/api/result.hpp"

#include <gtest/gtest.h>

#include <string>

namespace gyrocal {
namespace {

Result<int> parse_positive(int v) {
    if (v <= 0) {
        return make_error(Errc::protocol, "value " + std::to_string(v) + " is not positive");
    }
    return v;
}

TEST(Result, HoldsAValue) {
    const auto r = parse_positive(7);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value(), 7);
    EXPECT_EQ(r.value_or(0), 7);
}

TEST(Result, HoldsAnErrorWithCodeAndMessage) {
    const auto r = parse_positive(-3);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    EXPECT_EQ(r.error().describe(), "protocol: value -3 is not positive");
    EXPECT_EQ(r.value_or(42), 42);
}

TEST(Result, VoidResult) {
    const Result<void> good;
    EXPECT_TRUE(good.ok());
    const Result<void> bad = make_error(Errc::timeout, "no reply within 500 ms");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().describe(), "timeout: no reply within 500 ms");
}

TEST(Errc, EveryCodeHasItsName) {
    EXPECT_EQ(to_string(Errc::timeout), "timeout");
    EXPECT_EQ(to_string(Errc::io), "io");
    EXPECT_EQ(to_string(Errc::protocol), "protocol");
    EXPECT_EQ(to_string(Errc::invalid_state), "invalid_state");
    EXPECT_EQ(to_string(Errc::not_supported), "not_supported");
    EXPECT_EQ(to_string(Errc::fault), "fault");
    EXPECT_EQ(to_string(Errc::interrupted), "interrupted");
    EXPECT_EQ(to_string(Errc::invalid_argument), "invalid_argument");
}

}  // namespace
}  // namespace gyrocal
