#pragma once
// Framing of the control stream: bytes in, complete '\n'-terminated lines out.
//
// A line longer than the limit is reported once, as soon as it passes the limit (so the daemon
// can answer `oversized` without waiting for a newline that may never come), and the rest of it
// is skipped up to its '\n' without being buffered: the buffer never holds more than `limit`
// bytes, whatever the peer sends. One trailing '\r' is dropped and does not count against the
// limit; empty and blank lines (spaces, tabs) are ignored. The frames do not depend on how the
// stream is split into feed() calls.

#include <cstddef>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace gyrocal::control {

// A line that passed the limit; its content is gone.
struct OversizedLine {
    std::size_t limit = 0;

    bool operator==(const OversizedLine&) const = default;
};

// A complete line, without its '\n' (and '\r'), or the report of an oversized one.
using Frame = std::variant<std::string, OversizedLine>;

class LineAssembler {
  public:
    static constexpr std::size_t kDefaultLimit = 64 * 1024;

    explicit LineAssembler(std::size_t limit = kDefaultLimit) : limit_(limit) {}

    // The frames the bytes complete, in stream order. Bytes of an unfinished line stay buffered
    // for the next call.
    std::vector<Frame> feed(std::string_view bytes);

    // Bytes of the unfinished line held now; never more than limit(). A '\r' that ends the
    // bytes fed so far is not counted: it may turn out to be the line's ending.
    std::size_t buffered() const { return buffer_.size(); }
    // The assembler is skipping the rest of an oversized line.
    bool discarding() const { return discarding_; }
    std::size_t limit() const { return limit_; }

  private:
    // Adds bytes of the current line to the buffer, or reports the line oversized.
    void append(std::vector<Frame>& frames, std::string_view text);
    void complete_line(std::vector<Frame>& frames);

    std::size_t limit_;
    std::string buffer_;
    bool discarding_ = false;
    bool pending_cr_ = false;  // the last byte fed was a '\r', held out of buffer_
};

}  // namespace gyrocal::control
