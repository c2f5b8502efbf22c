// Fuzz target: the control stream's framing (control::LineAssembler). The first byte picks the
// line limit (a small one makes oversized lines common); the rest is the stream, fed once
// whole and once in chunks. Both must give exactly the frames of a reference written from the
// header's contract: lines split on '\n', one trailing '\r' dropped, blank lines ignored, a
// line over the limit reported once, as soon as it passes the limit. feed() documents no
// errors, so nothing is caught.

#include "gyrocal/control/line_assembler.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "fuzz_support.hpp"

namespace {

using gyrocal::control::Frame;
using gyrocal::control::LineAssembler;
using gyrocal::control::OversizedLine;

bool is_blank(std::string_view line) {
    return line.find_first_not_of(" \t") == std::string_view::npos;
}

struct Expected {
    std::vector<Frame> frames;
    std::size_t buffered = 0;  // bytes of the unfinished line the assembler holds
    bool discarding = false;   // the unfinished line already passed the limit
};

Expected reference(std::string_view stream, std::size_t limit) {
    Expected out;
    while (true) {
        const auto newline = stream.find('\n');
        std::string_view line = stream.substr(0, newline);
        // A '\r' at the end of an unfinished line may still turn out to be its ending, so it
        // does not count against the limit yet.
        if (!line.empty() && line.back() == '\r') {
            line.remove_suffix(1);
        }
        if (newline == std::string_view::npos) {
            out.discarding = line.size() > limit;
            out.buffered = out.discarding ? 0 : line.size();
            if (out.discarding) {
                out.frames.emplace_back(OversizedLine{limit});
            }
            return out;
        }
        if (line.size() > limit) {
            out.frames.emplace_back(OversizedLine{limit});
        } else if (!is_blank(line)) {
            out.frames.emplace_back(std::string{line});
        }
        stream.remove_prefix(newline + 1);
    }
}

void append(std::vector<Frame>& to, std::vector<Frame> frames) {
    for (auto& frame : frames) {
        to.push_back(std::move(frame));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) {
        return 0;
    }
    const std::size_t limit =
        (data[0] & 0x80U) != 0 ? LineAssembler::kDefaultLimit : 1 + (data[0] & 0x1FU);
    const std::string_view stream = gyrocal::fuzz::as_text(data + 1, size - 1);
    const Expected expected = reference(stream, limit);

    LineAssembler whole{limit};
    const auto at_once = whole.feed(stream);
    GYROCAL_FUZZ_CHECK(at_once == expected.frames);
    GYROCAL_FUZZ_CHECK(whole.buffered() == expected.buffered);
    GYROCAL_FUZZ_CHECK(whole.discarding() == expected.discarding);

    LineAssembler pieces{limit};
    gyrocal::fuzz::Splitter splitter{stream};
    std::vector<Frame> in_pieces;
    for (std::string_view rest = stream; !rest.empty();) {
        const std::size_t chunk = splitter.next(rest.size());
        append(in_pieces, pieces.feed(rest.substr(0, chunk)));
        rest.remove_prefix(chunk);
        GYROCAL_FUZZ_CHECK(pieces.buffered() <= limit);
    }
    GYROCAL_FUZZ_CHECK(in_pieces == expected.frames);
    GYROCAL_FUZZ_CHECK(pieces.buffered() == expected.buffered);
    GYROCAL_FUZZ_CHECK(pieces.discarding() == expected.discarding);
    return 0;
}
