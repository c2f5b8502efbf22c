#pragma once
// Base64 (RFC 4648 section 4, the standard alphabet with '=' padding), for the certificate the
// daemon sends as "pdf_base64" and the command line writes back to a file. OpenSSL's libcrypto
// does the coding (EVP_EncodeBlock, EVP_DecodeBlock); this checks what libcrypto lets through.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal {

// `bytes` as one line of base64, padded with '=' to a multiple of 4 characters.
std::string encode_base64(std::span<const std::uint8_t> bytes);
std::string encode_base64(std::string_view bytes);

// The bytes `text` encodes. ASCII whitespace (line breaks of wrapped text) is skipped; padding
// may be left out. Errc::protocol on a character outside the alphabet or data after the padding
// (both naming the offset in `text`), on padding alone or of the wrong length, or on a length
// that no encoding has (one character left over).
Result<std::string> decode_base64(std::string_view text);

}  // namespace gyrocal
