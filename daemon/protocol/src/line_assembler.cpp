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
        const std::string_view segment = ends_line ? bytes.substr(0, newline) : bytes;
        bytes.remove_prefix(ends_line ? newline + 1 : bytes.size());

        if (!discarding_) {
            // A '\r' that ends the line does not count against the limit.
            std::size_t counted = segment.size();
            if (ends_line && counted > 0 && segment.back() == '\r') {
                --counted;
            }
            if (buffer_.size() + counted > limit_) {
                frames.emplace_back(OversizedLine{limit_});
                buffer_.clear();
                buffer_.shrink_to_fit();
                discarding_ = true;
            } else {
                buffer_.append(segment.substr(0, counted));
            }
        }
        if (ends_line) {
            if (discarding_) {
                discarding_ = false;
            } else {
                complete_line(frames);
            }
        }
    }
    return frames;
}

void LineAssembler::complete_line(std::vector<Frame>& frames) {
    if (!buffer_.empty() && buffer_.back() == '\r') {
        buffer_.pop_back();  // the '\r' arrived in an earlier feed than its '\n'
    }
    if (!is_blank(buffer_)) {
        frames.emplace_back(std::move(buffer_));
    }
    buffer_.clear();
}

}  // namespace gyrocal::control
