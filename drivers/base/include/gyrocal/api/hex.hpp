#pragma once
// Hexadecimal digits, the one helper for every reader and writer of hex text (issue 29 item 2):
// the line protocol's and the serial frames' checksums and type bytes, the Modbus status bits
// in messages, SHA-256 digests, capture files' bytes, token ids and salts, and the HTTP front's
// percent escapes. Header-only and in gyrocal::api, the base every library may depend on.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace gyrocal {

enum class HexCase { lower, upper };

// 0–15 for '0'–'9', 'a'–'f' and 'A'–'F'; nothing for any other character.
constexpr std::optional<std::uint8_t> hex_digit_value(char c) {
    if (c >= '0' && c <= '9') {
        return static_cast<std::uint8_t>(c - '0');
    }
    if (c >= 'a' && c <= 'f') {
        return static_cast<std::uint8_t>(c - 'a' + 10);
    }
    if (c >= 'A' && c <= 'F') {
        return static_cast<std::uint8_t>(c - 'A' + 10);
    }
    return std::nullopt;
}

// '0'–'9' or 'a'–'f': the digits of a SHA-256 digest or a token id as gyrocal writes them.
constexpr bool is_lower_hex(char c) {
    return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
}

// The digit of the nibble `v` (0–15; higher bits are ignored).
constexpr char hex_digit(unsigned v, HexCase letters = HexCase::lower) {
    constexpr std::string_view kLower = "0123456789abcdef";
    constexpr std::string_view kUpper = "0123456789ABCDEF";
    return (letters == HexCase::lower ? kLower : kUpper)[v & 0x0FU];
}

// The two digits of one byte, the high nibble first: hex_byte(0x3C) == "3c".
inline std::string hex_byte(std::uint8_t b, HexCase letters = HexCase::lower) {
    const unsigned v = b;
    return {hex_digit(v >> 4U, letters), hex_digit(v, letters)};
}

// Two digits per byte, in order.
inline std::string to_hex(std::span<const std::uint8_t> bytes, HexCase letters = HexCase::lower) {
    std::string out;
    out.reserve(2 * bytes.size());
    for (const unsigned b : bytes) {
        out += hex_digit(b >> 4U, letters);
        out += hex_digit(b, letters);
    }
    return out;
}

// The same for bytes held in a string (a token's salt, a digest from libcrypto).
inline std::string to_hex(std::string_view bytes, HexCase letters = HexCase::lower) {
    std::string out;
    out.reserve(2 * bytes.size());
    for (const char c : bytes) {
        const unsigned b = static_cast<std::uint8_t>(c);
        out += hex_digit(b >> 4U, letters);
        out += hex_digit(b, letters);
    }
    return out;
}

// The bytes of `text` when it is an even number of hex digits (either case); nothing when its
// length is odd or a character is not a digit. from_hex("") is the empty string.
inline std::optional<std::string> from_hex(std::string_view text) {
    if (text.size() % 2 != 0) {
        return std::nullopt;
    }
    std::string out(text.size() / 2, '\0');
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto hi = hex_digit_value(text[2 * i]);
        const auto lo = hex_digit_value(text[2 * i + 1]);
        if (!hi || !lo) {
            return std::nullopt;
        }
        out[i] = static_cast<char>((unsigned{*hi} << 4U) | unsigned{*lo});
    }
    return out;
}

}  // namespace gyrocal
