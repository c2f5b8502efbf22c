#include "gyrocal/api/protocol/line_protocol.hpp"

#include <optional>

#include "gyrocal/api/hex.hpp"

namespace gyrocal::protocol {

namespace {

// The checksum's two digits are upper case on the wire; either case is read.
std::string hex2(std::uint8_t v) {
    return hex_byte(v, HexCase::upper);
}

bool printable(char c) {
    const auto b = static_cast<unsigned char>(c);
    return b >= 0x20 && b <= 0x7E;
}

}  // namespace

std::uint8_t line_checksum(std::string_view payload) {
    std::uint8_t sum = 0;
    for (const char c : payload) {
        sum ^= static_cast<std::uint8_t>(c);
    }
    return sum;
}

std::string frame_line(std::string_view payload) {
    std::string line;
    line.reserve(payload.size() + 5);
    line.append(payload);
    line += '*';
    line += hex2(line_checksum(payload));
    line += "\r\n";
    return line;
}

Result<std::string> parse_line(std::string_view line) {
    if (!line.empty() && line.back() == '\r') {
        line.remove_suffix(1);
    }
    const auto star = line.find('*');
    if (star == std::string_view::npos) {
        return make_error(Errc::protocol, "no '*' before the checksum in a line of " +
                                              std::to_string(line.size()) + " bytes");
    }
    const std::string_view payload = line.substr(0, star);
    const std::string_view sum_text = line.substr(star + 1);
    const auto hi = sum_text.size() == 2 ? hex_digit_value(sum_text[0]) : std::nullopt;
    const auto lo = sum_text.size() == 2 ? hex_digit_value(sum_text[1]) : std::nullopt;
    if (!hi || !lo) {
        return make_error(Errc::protocol, "checksum after '*' must be two hex digits, got " +
                                              std::to_string(sum_text.size()) + " byte(s)");
    }
    for (std::size_t i = 0; i < payload.size(); ++i) {
        if (!printable(payload[i])) {
            return make_error(Errc::protocol, "non-printable byte 0x" +
                                                  hex2(static_cast<std::uint8_t>(payload[i])) +
                                                  " at offset " + std::to_string(i));
        }
    }
    const auto got = static_cast<std::uint8_t>((*hi << 4U) | *lo);
    const std::uint8_t expected = line_checksum(payload);
    if (got != expected) {
        return make_error(Errc::protocol, "checksum mismatch: expected " + hex2(expected) +
                                              " (XOR of the payload), got " + hex2(got));
    }
    return std::string{payload};
}

LineFramer::LineFramer(std::size_t max_line) : max_line_(max_line) {}

std::vector<std::string> LineFramer::push(std::span<const std::uint8_t> bytes) {
    std::vector<std::string> lines;
    for (const std::uint8_t b : bytes) {
        if (b == '\n') {
            if (!partial_.empty() && partial_.back() == '\r') {
                partial_.pop_back();
            }
            if (discarding_ || partial_.size() > max_line_) {
                ++overlong_;
            } else if (!partial_.empty()) {
                lines.push_back(std::move(partial_));
            }
            partial_.clear();
            discarding_ = false;
            continue;
        }
        if (discarding_) {
            continue;
        }
        partial_ += static_cast<char>(b);
        // One byte of slack for the '\r' that may still precede the '\n'.
        if (partial_.size() > max_line_ + 1) {
            discarding_ = true;
            partial_.clear();
        }
    }
    return lines;
}

std::vector<std::string> LineFramer::push(std::string_view bytes) {
    return push(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                              bytes.size()));
}

}  // namespace gyrocal::protocol
