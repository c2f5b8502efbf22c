#pragma once
// Base64 (RFC 4648 section 4, the standard alphabet with '=' padding), for the certificate the
// daemon sends as "pdf_base64".

#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal::cli {

// The bytes `text` encodes. ASCII whitespace (line breaks of wrapped text) is skipped; padding
// may be left out. Errc::protocol, naming the offset, on a character outside the alphabet, on
// data after the padding, or on a length that no encoding has (one character left over).
Result<std::string> decode_base64(std::string_view text);

}  // namespace gyrocal::cli
