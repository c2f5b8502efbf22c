// Fuzz target: the turntable's line protocol, framing (protocol::LineFramer) and checking
// (protocol::parse_line). The first byte picks the framer's line limit (a small one makes
// overlong lines common); the rest is the stream, pushed once whole and once in chunks, which
// must give the same lines and overlong count. Each line, and the whole stream as one line,
// goes through parse_line; a payload it accepts must frame and parse back to itself. Errors
// are Results, so nothing is caught.

#include "gyrocal/api/protocol/line_protocol.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"

namespace {

using namespace gyrocal::protocol;

void check_line(std::string_view line) {
    const auto parsed = parse_line(line);
    if (!parsed) {
        return;
    }
    const std::string& payload = parsed.value();
    for (const char c : payload) {
        const auto b = static_cast<unsigned char>(c);
        GYROCAL_FUZZ_CHECK(b >= 0x20 && b <= 0x7E && c != '*');
    }
    const std::string framed = frame_line(payload);
    GYROCAL_FUZZ_CHECK(framed.size() == payload.size() + 5 && framed.ends_with("\r\n"));
    const auto again = parse_line(std::string_view{framed}.substr(0, framed.size() - 2));
    GYROCAL_FUZZ_CHECK(again.ok() && again.value() == payload);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::size_t max_line = (data[0] & 0x80U) != 0 ? 256 : 1 + (data[0] & 0x0FU);
    const std::string_view stream = gyrocal::fuzz::as_text(data + 1, size - 1);

    LineFramer whole{max_line};
    const auto lines = whole.push(stream);

    LineFramer pieces{max_line};
    gyrocal::fuzz::Splitter splitter{stream};
    std::vector<std::string> in_pieces;
    for (std::string_view rest = stream; !rest.empty();) {
        const std::size_t chunk = splitter.next(rest.size());
        for (auto& line : pieces.push(rest.substr(0, chunk))) {
            in_pieces.push_back(std::move(line));
        }
        rest.remove_prefix(chunk);
    }
    GYROCAL_FUZZ_CHECK(in_pieces == lines);
    GYROCAL_FUZZ_CHECK(pieces.overlong() == whole.overlong());

    for (const auto& line : lines) {
        GYROCAL_FUZZ_CHECK(!line.empty() && line.size() <= max_line);
        GYROCAL_FUZZ_CHECK(line.find('\n') == std::string::npos);
        check_line(line);
    }
    check_line(stream);
    return 0;
}
