#include "yaml_support.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <utility>

namespace gyrocal::protocol::detail {

void SortedSink::add(SourceLocation where, std::string field, std::string message) {
    diagnostics_.push_back(Diagnostic{std::move(where), std::move(field), std::move(message)});
}

void SortedSink::throw_if_any() {
    if (diagnostics_.empty()) {
        return;
    }
    std::stable_sort(diagnostics_.begin(), diagnostics_.end(), [](const auto& a, const auto& b) {
        return std::pair{a.where.line, a.where.column} < std::pair{b.where.line, b.where.column};
    });
    throw InputError(std::exchange(diagnostics_, {}));
}

std::string read_text(const std::filesystem::path& path) {
    // Through the YAML reader's checked read: a regular file, never read past its size limit
    // (a protocol file named /dev/zero must not exhaust memory).
    return read_yaml_text(path.string());
}

std::optional<std::int64_t> parse_integer(std::string_view text) {
    bool negative = false;
    if (!text.empty() && (text.front() == '+' || text.front() == '-')) {
        negative = text.front() == '-';
        text.remove_prefix(1);
    }
    int base = 10;
    if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
        base = 16;
        text.remove_prefix(2);
    }
    // from_chars would accept a second sign; only digits may follow here.
    if (text.empty() || text.front() == '+' || text.front() == '-') {
        return std::nullopt;
    }
    std::uint64_t magnitude = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, magnitude, base);
    if (ec != std::errc{} || ptr != end) {
        return std::nullopt;
    }
    constexpr auto kMaxPositive =
        static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    if (negative) {
        if (magnitude > kMaxPositive + 1) {
            return std::nullopt;
        }
        // -(2^63) has no positive counterpart, so negate in unsigned arithmetic.
        return static_cast<std::int64_t>(~magnitude + 1);
    }
    if (magnitude > kMaxPositive) {
        return std::nullopt;
    }
    return static_cast<std::int64_t>(magnitude);
}

}  // namespace gyrocal::protocol::detail
