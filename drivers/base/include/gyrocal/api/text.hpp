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

namespace gyrocal {

// Why `text` is not an acceptable name, or nothing. Refused: invalid UTF-8, NUL and every other
// control character (C0, DEL, C1), the line and paragraph separators and the bidirectional
// overrides (U+202A..U+202E, U+2066..U+2069, which reorder what a reader sees), and more than
// `max_bytes` bytes.
std::optional<std::string> text_problem(std::string_view text, std::size_t max_bytes);

// `text` with every character text_problem() refuses written as an escape (\n, \t, \r, \e,
// \xNN for other bytes, \u{XXXX} for the refused code points), and invalid UTF-8 bytes as \xNN:
// safe for a log line or a terminal, and still readable.
std::string printable(std::string_view text);

}  // namespace gyrocal
