#include "gyrocal/cli/base64.hpp"

#include <array>
#include <cstdint>

namespace gyrocal::cli {

namespace {

constexpr int kNotInAlphabet = -1;

constexpr std::array<int, 256> make_table() {
    std::array<int, 256> table{};
    table.fill(kNotInAlphabet);
    constexpr std::string_view kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (std::size_t i = 0; i < kAlphabet.size(); ++i) {
        table[static_cast<unsigned char>(kAlphabet[i])] = static_cast<int>(i);
    }
    return table;
}

constexpr std::array<int, 256> kTable = make_table();

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

}  // namespace

Result<std::string> decode_base64(std::string_view text) {
    std::string bytes;
    bytes.reserve(text.size() / 4 * 3 + 3);
    std::uint32_t accumulator = 0;
    int sextets = 0;  // held in the accumulator, 0..3
    std::size_t padding = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (is_space(c)) {
            continue;
        }
        if (c == '=') {
            ++padding;
            continue;
        }
        const int value = kTable[static_cast<unsigned char>(c)];
        if (value == kNotInAlphabet) {
            return make_error(Errc::protocol,
                              "base64: invalid character at offset " + std::to_string(i));
        }
        if (padding > 0) {
            return make_error(Errc::protocol,
                              "base64: data after the padding at offset " + std::to_string(i));
        }
        accumulator = (accumulator << 6) | static_cast<std::uint32_t>(value);
        if (++sextets == 4) {
            bytes.push_back(static_cast<char>((accumulator >> 16) & 0xFF));
            bytes.push_back(static_cast<char>((accumulator >> 8) & 0xFF));
            bytes.push_back(static_cast<char>(accumulator & 0xFF));
            accumulator = 0;
            sextets = 0;
        }
    }
    // A final group of 2 or 3 characters carries 1 or 2 bytes; its padding, if any, completes
    // it to 4. One character alone carries no whole byte.
    switch (sextets) {
        case 0:
            if (padding != 0) {
                return make_error(Errc::protocol, "base64: padding without data before it");
            }
            break;
        case 1:
            return make_error(Errc::protocol, "base64: truncated (one character left over)");
        case 2:
            if (padding != 0 && padding != 2) {
                return make_error(Errc::protocol, "base64: wrong padding");
            }
            bytes.push_back(static_cast<char>((accumulator >> 4) & 0xFF));
            break;
        default:  // 3
            if (padding != 0 && padding != 1) {
                return make_error(Errc::protocol, "base64: wrong padding");
            }
            bytes.push_back(static_cast<char>((accumulator >> 10) & 0xFF));
            bytes.push_back(static_cast<char>((accumulator >> 2) & 0xFF));
            break;
    }
    return bytes;
}

}  // namespace gyrocal::cli
