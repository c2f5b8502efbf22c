#include "gyrocal/api/base64.hpp"

#include <openssl/evp.h>

#include <algorithm>
#include <cstddef>

namespace gyrocal {

namespace {

constexpr std::string_view kAlphabet =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr std::string_view kSpace = " \t\n\r\f\v";

// libcrypto takes lengths as int; these pieces keep every call far below INT_MAX. A piece of
// whole 3-byte groups encodes to whole 4-character groups, and the other way round.
constexpr std::size_t kEncodePiece = 3 * 4096;
constexpr std::size_t kDecodePiece = 4 * 4096;

const unsigned char* as_uchar(const char* p) {
    return reinterpret_cast<const unsigned char*>(p);
}
unsigned char* as_uchar(char* p) {
    return reinterpret_cast<unsigned char*>(p);
}

bool is_space(char c) {
    return kSpace.find(c) != std::string_view::npos;
}

}  // namespace

std::string encode_base64(std::span<const std::uint8_t> bytes) {
    const std::size_t size = (bytes.size() + 2) / 3 * 4;
    std::string out(size + 1, '\0');  // + the NUL each EVP_EncodeBlock writes after its piece
    std::size_t written = 0;
    for (std::size_t i = 0; i < bytes.size(); i += kEncodePiece) {
        const std::size_t n = std::min(kEncodePiece, bytes.size() - i);
        written += static_cast<std::size_t>(
            EVP_EncodeBlock(as_uchar(out.data() + written), bytes.data() + i, static_cast<int>(n)));
    }
    out.resize(written);
    return out;
}

std::string encode_base64(std::string_view bytes) {
    return encode_base64(std::span<const std::uint8_t>{as_uchar(bytes.data()), bytes.size()});
}

Result<std::string> decode_base64(std::string_view text) {
    // EVP_DecodeBlock refuses characters outside the alphabet but takes '=' anywhere as a zero
    // sextet and needs whole groups of 4, so the padding is checked and completed here.
    std::string allowed{kAlphabet};
    allowed += '=';
    allowed += kSpace;
    if (const auto bad = text.find_first_not_of(allowed); bad != std::string_view::npos) {
        return make_error(Errc::protocol,
                          "base64: invalid character at offset " + std::to_string(bad));
    }
    const std::string padding_or_space = "=" + std::string{kSpace};
    if (const auto pad = text.find('='); pad != std::string_view::npos) {
        if (const auto after = text.find_first_not_of(padding_or_space, pad);
            after != std::string_view::npos) {
            return make_error(Errc::protocol,
                              "base64: data after the padding at offset " + std::to_string(after));
        }
    }
    std::string group{text};
    std::erase_if(group, is_space);
    const auto padding = static_cast<std::size_t>(std::count(group.begin(), group.end(), '='));
    const std::size_t data = group.size() - padding;
    if (padding > 0 && data == 0) {
        return make_error(Errc::protocol, "base64: padding without data before it");
    }
    if (data % 4 == 1) {
        return make_error(Errc::protocol, "base64: truncated (one character left over)");
    }
    if (padding > 0 && (padding > 2 || (data + padding) % 4 != 0)) {
        return make_error(Errc::protocol, "base64: wrong padding");
    }
    // The last group completed to 4 characters: EVP_DecodeBlock then decodes its '=' as zero
    // bytes, which are dropped again below, one per '='.
    const std::size_t missing = (4 - data % 4) % 4;
    group.resize(data);
    group.append(missing, '=');

    std::string bytes(group.size() / 4 * 3, '\0');
    std::size_t written = 0;
    for (std::size_t i = 0; i < group.size(); i += kDecodePiece) {
        const std::size_t n = std::min(kDecodePiece, group.size() - i);
        const int length = EVP_DecodeBlock(as_uchar(bytes.data() + written),
                                           as_uchar(group.data() + i), static_cast<int>(n));
        if (length < 0 || static_cast<std::size_t>(length) != n / 4 * 3) {
            return make_error(Errc::protocol, "base64: libcrypto refused the text");
        }
        written += static_cast<std::size_t>(length);
    }
    bytes.resize(written - missing);
    return bytes;
}

}  // namespace gyrocal
