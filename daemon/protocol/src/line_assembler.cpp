#include "gyrocal/control/line_assembler.hpp"

namespace gyrocal::control {

namespace {

bool is_blank(std::string_view line) {
    return line.find_first_not_of(" \t") == std::string_view::npos;
}

}  // namespace

std::vector<Frame> LineAssembler::feed(std::string_view bytes) {
    std::vector<Frame> frames;
    while (!bytes.empty()) {
        const auto newline = bytes.find('\n');
        const bool ends_line = newline != std::string_view::npos;
        std::string_view segment = ends_line ? bytes.substr(0, newline) : bytes;
        bytes.remove_prefix(ends_line ? newline + 1 : bytes.size());

        if (!segment.empty()) {
            // More of the line came after a held '\r', so that '\r' was content after all.
            if (pending_cr_) {
                pending_cr_ = false;
                append(frames, "\r");
            }
            // A '\r' at the end of what has come so far may be the line's ending: it is held
            // out of the buffer (and the limit) until the next byte says which it is, so a
            // line is framed the same however the stream is split.
            if (segment.back() == '\r') {
                pending_cr_ = true;
                segment.remove_suffix(1);
            }
            append(frames, segment);
        }
        if (ends_line) {
            pending_cr_ = false;  // the line's ending: dropped
            if (discarding_) {
                discarding_ = false;
            } else {
                complete_line(frames);
            }
        }
    }
    return frames;
}

void LineAssembler::append(std::vector<Frame>& frames, std::string_view text) {
    if (discarding_) {
        return;
    }
    if (buffer_.size() + text.size() > limit_) {
        frames.emplace_back(OversizedLine{limit_});
        buffer_.clear();
        buffer_.shrink_to_fit();
        discarding_ = true;
        return;
    }
    buffer_.append(text);
}

void LineAssembler::complete_line(std::vector<Frame>& frames) {
    if (!is_blank(buffer_)) {
        frames.emplace_back(std::move(buffer_));
    }
    buffer_.clear();
}

}  // namespace gyrocal::control
