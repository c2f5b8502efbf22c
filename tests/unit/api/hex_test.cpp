// The one hex helper (gyrocal/api/hex.hpp) against values worked out by hand: each digit's
// value from its position in "0123456789abcdef", bytes from their nibbles (0x3C = 3 * 16 + 12),
// and SHA-256("abc")'s first bytes as FIPS 180-2 appendix B.1 prints them.

#include "gyrocal/api/hex.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>

namespace gyrocal {
namespace {

TEST(HexDigitValue, EveryDigitInBothCasesAndNothingElse) {
    const std::string lower = "0123456789abcdef";
    const std::string upper = "0123456789ABCDEF";
    for (std::size_t v = 0; v < 16; ++v) {
        EXPECT_EQ(hex_digit_value(lower[v]), v) << lower[v];
        EXPECT_EQ(hex_digit_value(upper[v]), v) << upper[v];
    }
    // The neighbours of the ranges in ASCII: '/' before '0', ':' after '9', '@' before 'A',
    // 'G' after 'F', '`' before 'a', 'g' after 'f'.
    for (const char c : std::string{"/:@G`g x\0", 9}) {
        EXPECT_FALSE(hex_digit_value(c).has_value()) << static_cast<int>(c);
    }
}

TEST(IsLowerHex, LowerDigitsOnly) {
    EXPECT_TRUE(is_lower_hex('0'));
    EXPECT_TRUE(is_lower_hex('9'));
    EXPECT_TRUE(is_lower_hex('a'));
    EXPECT_TRUE(is_lower_hex('f'));
    EXPECT_FALSE(is_lower_hex('A'));
    EXPECT_FALSE(is_lower_hex('F'));
    EXPECT_FALSE(is_lower_hex('g'));
}

TEST(HexByte, HighNibbleFirstInTheCaseAsked) {
    EXPECT_EQ(hex_byte(0x00), "00");
    EXPECT_EQ(hex_byte(0x3C), "3c");  // 3 * 16 + 12 = 60
    EXPECT_EQ(hex_byte(60, HexCase::upper), "3C");
    EXPECT_EQ(hex_byte(255), "ff");
    EXPECT_EQ(hex_byte(0xA5, HexCase::upper), "A5");
    EXPECT_EQ(hex_digit(0x1F), 'f');  // only the low nibble counts
}

TEST(ToHex, BytesInOrder) {
    // SHA-256("abc") begins ba 78 16 bf (FIPS 180-2, B.1).
    const std::array<std::uint8_t, 4> digest_start = {0xBA, 0x78, 0x16, 0xBF};
    EXPECT_EQ(to_hex(digest_start), "ba7816bf");
    EXPECT_EQ(to_hex(digest_start, HexCase::upper), "BA7816BF");
    EXPECT_EQ(to_hex(std::string{"\x00\x7f\x80\xff", 4}), "007f80ff");
    EXPECT_EQ(to_hex(std::string{}), "");
}

TEST(FromHex, EvenDigitsOfEitherCase) {
    EXPECT_EQ(from_hex(""), std::string{});
    EXPECT_EQ(from_hex("ba7816bf"), (std::string{"\xba\x78\x16\xbf", 4}));
    EXPECT_EQ(from_hex("BA7816BF"), from_hex("ba7816bf"));
    EXPECT_EQ(from_hex("00ff"), (std::string{"\x00\xff", 2}));
    EXPECT_FALSE(from_hex("abc").has_value());  // odd length
    EXPECT_FALSE(from_hex("0g").has_value());   // 'g' is not a digit
    EXPECT_FALSE(from_hex("g0").has_value());
    EXPECT_FALSE(from_hex(" 0").has_value());
}

TEST(FromHex, UndoesToHexForEveryByte) {
    std::string all;
    for (int b = 0; b < 256; ++b) {
        all += static_cast<char>(b);
    }
    EXPECT_EQ(from_hex(to_hex(all)), all);
    EXPECT_EQ(from_hex(to_hex(all, HexCase::upper)), all);
    EXPECT_EQ(to_hex(all).size(), 512U);
}

}  // namespace
}  // namespace gyrocal
