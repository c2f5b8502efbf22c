#include "gyrocal/api/text.hpp"

#include <cstdint>
#include <cstdio>

#include "gyrocal/api/hex.hpp"

namespace gyrocal {

namespace {

// One UTF-8 sequence decoded at `text[i]`: its code point and length, or length 0 when the
// bytes are not well-formed UTF-8 (overlong forms, surrogates and values past U+10FFFF too).
struct Decoded {
    char32_t code = 0;
    std::size_t length = 0;
};

Decoded decode_utf8(std::string_view text, std::size_t i) {
    const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[i + k]); };
    const std::uint8_t b0 = byte(0);
    if (b0 < 0x80U) {
        return {b0, 1};
    }
    std::size_t length = 0;
    char32_t code = 0;
    char32_t min = 0;
    if ((b0 & 0xE0U) == 0xC0U) {
        length = 2, code = b0 & 0x1FU, min = 0x80;
    } else if ((b0 & 0xF0U) == 0xE0U) {
        length = 3, code = b0 & 0x0FU, min = 0x800;
    } else if ((b0 & 0xF8U) == 0xF0U) {
        length = 4, code = b0 & 0x07U, min = 0x10000;
    } else {
        return {};
    }
    if (i + length > text.size()) {
        return {};
    }
    for (std::size_t k = 1; k < length; ++k) {
        if ((byte(k) & 0xC0U) != 0x80U) {
            return {};
        }
        code = (code << 6U) | (byte(k) & 0x3FU);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
        return {};
    }
    return {code, length};
}

bool is_control(char32_t c) {
    return c < 0x20 || c == 0x7F || (c >= 0x80 && c <= 0x9F) || c == 0x2028 || c == 0x2029 ||
           (c >= 0x202A && c <= 0x202E) || (c >= 0x2066 && c <= 0x2069);
}

// Unicode 15 §23.7: 32 in the Arabic Presentation Forms-A block and two at each plane's end.
bool is_noncharacter(char32_t c) {
    return (c >= 0xFDD0 && c <= 0xFDEF) || (c & 0xFFFEU) == 0xFFFEU;
}

bool refused(char32_t c) {
    return is_control(c) || is_noncharacter(c);
}

std::string escaped_byte(std::uint8_t b) {
    return "\\x" + hex_byte(b, HexCase::upper);
}

}  // namespace

std::optional<TextFault> first_text_fault(std::string_view text, bool allow_line_breaks) {
    for (std::size_t i = 0; i < text.size();) {
        const Decoded d = decode_utf8(text, i);
        if (d.length == 0) {
            return TextFault{TextFault::Kind::invalid_utf8, i, static_cast<std::uint8_t>(text[i])};
        }
        const bool line_break = d.code == '\t' || d.code == '\n' || d.code == '\r';
        if (is_noncharacter(d.code)) {
            return TextFault{TextFault::Kind::noncharacter, i, d.code};
        }
        if (is_control(d.code) && !(allow_line_breaks && line_break)) {
            return TextFault{TextFault::Kind::control, i, d.code};
        }
        i += d.length;
    }
    return std::nullopt;
}

std::optional<std::string> text_problem(std::string_view text, std::size_t max_bytes) {
    if (text.size() > max_bytes) {
        return "is " + std::to_string(text.size()) + " bytes long, more than the limit of " +
               std::to_string(max_bytes);
    }
    const auto fault = first_text_fault(text);
    if (!fault) {
        return std::nullopt;
    }
    const std::string at = " at byte " + std::to_string(fault->byte);
    char code[16];
    std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(fault->code));
    switch (fault->kind) {
        case TextFault::Kind::invalid_utf8:
            return "is not valid UTF-8 (byte " + std::to_string(fault->byte) + ")";
        case TextFault::Kind::noncharacter:
            return std::string{"contains the noncharacter "} + code + at +
                   " (a code point Unicode reserves as never a character)";
        case TextFault::Kind::control:
            break;
    }
    return std::string{"contains the control character "} + code + at +
           " (names are printable text)";
}

std::vector<char32_t> code_points(std::string_view text) {
    std::vector<char32_t> out;
    for (std::size_t i = 0; i < text.size();) {
        const Decoded d = decode_utf8(text, i);
        if (d.length == 0) {
            ++i;
            continue;
        }
        out.push_back(d.code);
        i += d.length;
    }
    return out;
}

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const Decoded d = decode_utf8(text, i);
        if (d.length == 0) {
            out += escaped_byte(static_cast<std::uint8_t>(text[i]));
            ++i;
            continue;
        }
        if (!refused(d.code)) {
            out.append(text.substr(i, d.length));
        } else if (d.code == '\n') {
            out += "\\n";
        } else if (d.code == '\r') {
            out += "\\r";
        } else if (d.code == '\t') {
            out += "\\t";
        } else if (d.code == 0x1B) {
            out += "\\e";
        } else if (d.code < 0x80) {
            out += escaped_byte(static_cast<std::uint8_t>(d.code));
        } else {
            char buf[16];
            std::snprintf(buf, sizeof buf, "\\u{%04X}", static_cast<unsigned>(d.code));
            out += buf;
        }
        i += d.length;
    }
    return out;
}

}  // namespace gyrocal
