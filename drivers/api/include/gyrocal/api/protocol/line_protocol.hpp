#pragma once
// The ASCII line protocol of the serial turntable. A line is `<payload>*<XX>\r\n`, where XX is
// two hex digits of the XOR of every payload byte (as in NMEA 0183, minus the leading '$'),
// and the payload is printable ASCII (0x20-0x7E) without '*'. Framing (LineFramer, splitting a
// byte stream into lines) is separate from decoding (parse_line, checking one line), as in
// gpsd's get_packet / parse_packet, so each is tested on bytes without any I/O.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/result.hpp"

namespace gyrocal::protocol {

// XOR of every byte of `payload`.
std::uint8_t line_checksum(std::string_view payload);

// Appends "*XX\r\n" (uppercase hex). The payload must be printable ASCII without '*'; that is
// the caller's contract and is not checked here (parse_line checks it on the other side).
std::string frame_line(std::string_view payload);

// Checks one line, given without its "\r\n" (a trailing '\r' is tolerated), and returns the
// payload. Errc::protocol for: no '*', anything but two hex digits after it (upper- or
// lowercase accepted), a checksum mismatch (the message gives the expected and received
// values), a non-printable payload byte.
Result<std::string> parse_line(std::string_view line);

// Splits a byte stream into lines on '\n'. Owned by one reader thread; not thread-safe.
class LineFramer {
  public:
    // max_line: the longest line kept, counted without its "\r\n".
    explicit LineFramer(std::size_t max_line = 256);

    // Feeds bytes; returns each line completed by them, without "\r\n", in order. A partial
    // line is kept for the next call. A line longer than max_line is discarded up to its '\n'
    // and counted in overlong(); an empty line is skipped.
    std::vector<std::string> push(std::span<const std::uint8_t> bytes);
    std::vector<std::string> push(std::string_view bytes);

    std::uint64_t overlong() const { return overlong_; }

  private:
    std::size_t max_line_;
    std::string partial_;
    bool discarding_ = false;  // the current line already exceeded max_line_
    std::uint64_t overlong_ = 0;
};

}  // namespace gyrocal::protocol
