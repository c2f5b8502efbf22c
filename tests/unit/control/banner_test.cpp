// The gpsd-style version banner: its exact bytes, and parsing it back.

#include "gyrocal/control/banner.hpp"

#include <gtest/gtest.h>

#include <string>

namespace gyrocal::control {
namespace {

// The release is CMake's project(VERSION), the one version of --version, the banner and the
// certificate (issue 15).
TEST(Banner, ThisBuildAnnouncesReleaseAndProtocol) {
    EXPECT_EQ(encode_banner(current_version()),
              std::string{"{\"class\":\"VERSION\",\"release\":\""} + GYROCAL_PROJECT_VERSION +
                  "\",\"proto_major\":1,\"proto_minor\":0}\n");
}

TEST(Banner, RoundTrips) {
    const Version version{"2.3.4-rc1", 1, 7};
    const auto parsed = parse_banner(encode_banner(version));
    ASSERT_TRUE(parsed.ok()) << parsed.error().describe();
    EXPECT_EQ(parsed.value(), version);
    EXPECT_TRUE(compatible(parsed.value()));  // same major, newer minor: compatible
}

TEST(Banner, OtherMajorIsIncompatible) {
    EXPECT_FALSE(compatible(Version{"9.0.0", 2, 0}));
    EXPECT_FALSE(compatible(Version{"0.0.1", 0, 9}));
}

TEST(Banner, ParsesGpsdStyleKeyOrderAndExtraKeys) {
    const auto parsed = parse_banner(
        R"({"proto_minor":0,"rev":"x","proto_major":1,"release":"0.1.0","class":"VERSION"})");
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(parsed.value(), (Version{"0.1.0", 1, 0}));
}

TEST(Banner, RefusesWhatIsNotABanner) {
    for (const std::string& line : {
             std::string{"garbage"},
             std::string{"[1,2]"},
             std::string{R"({"class":"EVENT","release":"0.1.0","proto_major":1,"proto_minor":0})"},
             std::string{R"({"class":"VERSION","proto_major":1,"proto_minor":0})"},
             std::string{
                 R"({"class":"VERSION","release":"0.1.0","proto_major":"1","proto_minor":0})"},
             std::string{
                 R"({"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":-1})"},
             std::string{R"({"class":"VERSION","release":"0.1.0","proto_major":1})"},
         }) {
        const auto parsed = parse_banner(line);
        ASSERT_FALSE(parsed.ok()) << line;
        EXPECT_EQ(parsed.error().code, Errc::protocol) << line;
    }
}

TEST(Banner, ErrorNamesTheField) {
    const auto parsed =
        parse_banner(R"({"class":"VERSION","release":"0.1.0","proto_major":1.5,"proto_minor":0})");
    ASSERT_FALSE(parsed.ok());
    EXPECT_NE(parsed.error().message.find("'proto_major'"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal::control
