// Base64 encoding and decoding against the test vectors of RFC 4648 section 10, and the ways
// text can fail to be base64.

#include "gyrocal/api/base64.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace gyrocal {
namespace {

std::string decoded(const std::string& text) {
    const auto bytes = decode_base64(text);
    EXPECT_TRUE(bytes.ok()) << text << ": " << (bytes.ok() ? "" : bytes.error().message);
    return bytes.ok() ? bytes.value() : std::string{"<error>"};
}

TEST(EncodeBase64, Rfc4648Vectors) {
    EXPECT_EQ(encode_base64(""), "");
    EXPECT_EQ(encode_base64("f"), "Zg==");
    EXPECT_EQ(encode_base64("fo"), "Zm8=");
    EXPECT_EQ(encode_base64("foo"), "Zm9v");
    EXPECT_EQ(encode_base64("foob"), "Zm9vYg==");
    EXPECT_EQ(encode_base64("fooba"), "Zm9vYmE=");
    EXPECT_EQ(encode_base64("foobar"), "Zm9vYmFy");
}

TEST(EncodeBase64, BytesAndTheLastTwoLetters) {
    // 00 FF FE: 000000 001111 111111 111110 -> A P / +
    EXPECT_EQ(encode_base64(std::vector<std::uint8_t>{0x00, 0xFF, 0xFE}), "AP/+");
    // FB EF BE: 111110 111110 111110 111110 -> + + + +
    EXPECT_EQ(encode_base64(std::vector<std::uint8_t>{0xFB, 0xEF, 0xBE}), "++++");
}

TEST(Base64, ALongTextRoundTripsAcrossLibcryptoPieces) {
    // 100001 bytes: more than one piece handed to libcrypto (12288 bytes, 16384 characters),
    // and a last group of 2 bytes. Every 3 bytes "\0\x10\x83" encode as "ABCD" (000000 000001
    // 000010 000011); 100001 = 3 * 33333 + 2, and the last "\0\x10" is "ABA=" (000000 000001
    // 000000, then padding).
    std::string bytes;
    for (int i = 0; i < 33333; ++i) {
        bytes += std::string{"\0\x10\x83", 3};
    }
    bytes += std::string{"\0\x10", 2};
    std::string expected;
    for (int i = 0; i < 33333; ++i) {
        expected += "ABCD";
    }
    expected += "ABA=";
    const std::string text = encode_base64(bytes);
    EXPECT_EQ(text, expected);
    EXPECT_EQ(decoded(text), bytes);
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
    EXPECT_FALSE(decode_base64("Zm9v====").ok());  // padding after a whole group
    EXPECT_FALSE(decode_base64("Zm9===").ok());    // 3 characters need 1 '='
    EXPECT_FALSE(decode_base64("=Zg=").ok());      // padding first
    EXPECT_EQ(decode_base64("Zm9v!").error().code, Errc::protocol);
}

}  // namespace
}  // namespace gyrocal
