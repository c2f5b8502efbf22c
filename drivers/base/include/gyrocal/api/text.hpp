#pragma once
// Text that reaches a log line, a terminal or a journal row from outside: a client, a file, a
// device. A name with '\n', an ESC sequence or a syslog "<3>" prefix must not forge a log line
// or repaint an operator's terminal, and a NUL must not cut a name short in a C API. So names
// from outside are checked (printable UTF-8, bounded), and whatever is printed passes through
// printable(). The control API (control/text.hpp) and the token store both check with it.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gyrocal {

// The one rule for the characters of a name (issue 30.5), applied at the door (the control API,
// token creation) and by the certificate's writers, so nothing accepted at `start` breaks a
// session when its certificate is drawn. Refused: invalid UTF-8 (overlong forms, surrogates,
// past U+10FFFF), NUL and every other control character (C0, DEL, C1), the line and paragraph
// separators and the bidirectional overrides (U+202A..U+202E, U+2066..U+2069, which reorder
// what a reader sees), and the noncharacters (U+FDD0..U+FDEF and the last two code points of
// every plane, U+FFFE, U+FFFF, U+1FFFE, …: Unicode 15 §23.7, which XML 1.0 cannot carry).
// Free text (an address) may keep its line breaks: `allow_line_breaks` lets \t, \n and \r
// through.
struct TextFault {
    enum class Kind { invalid_utf8, control, noncharacter };
    Kind kind = Kind::invalid_utf8;
    std::size_t byte = 0;  // where in the text
    char32_t code = 0;     // the refused code point (invalid_utf8: the byte at `byte`)
};
std::optional<TextFault> first_text_fault(std::string_view text, bool allow_line_breaks = false);

// Why `text` is not an acceptable name, or nothing: first_text_fault() in words, naming the
// code point and its byte ("contains the noncharacter U+FFFE at byte 3"), or more than
// `max_bytes` bytes.
std::optional<std::string> text_problem(std::string_view text, std::size_t max_bytes);

// The code points of `text`, in order; bytes that are not well-formed UTF-8 are skipped.
std::vector<char32_t> code_points(std::string_view text);

// `text` with every character text_problem() refuses written as an escape (\n, \t, \r, \e,
// \xNN for other bytes, \u{XXXX} for the refused code points), and invalid UTF-8 bytes as \xNN:
// safe for a log line or a terminal, and still readable.
std::string printable(std::string_view text);

}  // namespace gyrocal
