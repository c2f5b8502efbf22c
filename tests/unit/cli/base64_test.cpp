// Base64 decoding against the test vectors of RFC 4648 section 10, and the ways text can fail
// to be base64.

#include "gyrocal/cli/base64.hpp"

#include <gtest/gtest.h>

#include <string>

namespace gyrocal::cli {
namespace {

std::string decoded(const std::string& text) {
    const auto bytes = decode_base64(text);
    EXPECT_TRUE(bytes.ok()) << text << ": " << (bytes.ok() ? "" : bytes.error().message);
    return bytes.ok() ? bytes.value() : std::string{"<error>"};
}

TEST(DecodeBase64, Rfc4648Vectors) {
    EXPECT_EQ(decoded(""), "");
    EXPECT_EQ(decoded("Zg=="), "f");
    EXPECT_EQ(decoded("Zm8="), "fo");
    EXPECT_EQ(decoded("Zm9v"), "foo");
    EXPECT_EQ(decoded("Zm9vYg=="), "foob");
    EXPECT_EQ(decoded("Zm9vYmE="), "fooba");
    EXPECT_EQ(decoded("Zm9vYmFy"), "foobar");
}

TEST(DecodeBase64, EveryByteValueAndTheLastTwoLetters) {
    // 00 FF FE: 000000 001111 111111 111110 -> A P / +
    EXPECT_EQ(decoded("AP/+"), (std::string{"\x00\xff\xfe", 3}));
    // FB EF BE: 111110 111110 111110 111110 -> + + + +
    EXPECT_EQ(decoded("++++"), "\xfb\xef\xbe");
}

TEST(DecodeBase64, LineBreaksAreSkippedAndPaddingMayBeLeftOut) {
    EXPECT_EQ(decoded("Zm9v\r\nYmFy\n"), "foobar");
    EXPECT_EQ(decoded("Zg"), "f");
    EXPECT_EQ(decoded("Zm8"), "fo");
}

TEST(DecodeBase64, RefusesWhatNoEncoderWrites) {
    EXPECT_FALSE(decode_base64("Zm9v!").ok());     // outside the alphabet
    EXPECT_FALSE(decode_base64("Zm9-").ok());      // base64url, not this alphabet
    EXPECT_FALSE(decode_base64("Z").ok());         // one character: no whole byte
    EXPECT_FALSE(decode_base64("Zm9vY").ok());     // the same after a full group
    EXPECT_FALSE(decode_base64("Zg==Zg==").ok());  // data after the padding
    EXPECT_FALSE(decode_base64("Zg=").ok());       // 2 characters need 2 '='
    EXPECT_FALSE(decode_base64("====").ok());      // padding alone
    EXPECT_EQ(decode_base64("Zm9v!").error().code, Errc::protocol);
}

}  // namespace
}  // namespace gyrocal::cli
