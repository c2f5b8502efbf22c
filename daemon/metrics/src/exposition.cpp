#include "gyrocal/metrics/exposition.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <system_error>

namespace gyrocal::metrics {

namespace {

constexpr std::string_view kPrefix = "gyrocal_";
constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

// The length of the well-formed UTF-8 sequence at s[i] (RFC 3629 table 3: no overlong form,
// no surrogate, nothing above U+10FFFF), or 0 when the byte there begins none.
std::size_t utf8_length(std::string_view s, std::size_t i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
    const auto cont = [&](std::size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
        return i + k < s.size() && byte(k) >= lo && byte(k) <= hi;
    };
    const unsigned b = byte(0);
    if (b < 0x80) {
        return 1;
    }
    if (b >= 0xC2 && b <= 0xDF) {
        return cont(1) ? 2 : 0;
    }
    if (b >= 0xE0 && b <= 0xEF) {
        const unsigned lo = b == 0xE0 ? 0xA0 : 0x80;  // E0: no overlong
        const unsigned hi = b == 0xED ? 0x9F : 0xBF;  // ED: no surrogate
        return cont(1, lo, hi) && cont(2) ? 3 : 0;
    }
    if (b >= 0xF0 && b <= 0xF4) {
        const unsigned lo = b == 0xF0 ? 0x90 : 0x80;  // F0: no overlong
        const unsigned hi = b == 0xF4 ? 0x8F : 0xBF;  // F4: nothing above U+10FFFF
        return cont(1, lo, hi) && cont(2) && cont(3) ? 4 : 0;
    }
    return 0;
}

// Copies `s` with the escapes `escape_quote` selects, and U+FFFD for every byte that begins
// no well-formed sequence.
std::string escape(std::string_view s, bool escape_quote) {
    std::string out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t n = utf8_length(s, i);
        if (n == 0) {
            out += kReplacement;
            ++i;
            continue;
        }
        const char c = s[i];
        if (c == '\\') {
            out += "\\\\";
        } else if (c == '\n') {
            out += "\\n";
        } else if (c == '"' && escape_quote) {
            out += "\\\"";
        } else {
            out.append(s.substr(i, n));
        }
        i += n;
    }
    return out;
}

bool is_lower_snake(std::string_view s) {
    for (const char c : s) {
        if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) {
            return false;
        }
    }
    return true;
}

bool ends_with(std::string_view s, std::string_view tail) {
    return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

// The format's label name, [a-zA-Z_][a-zA-Z0-9_]*; `__` begins the names Prometheus keeps.
bool is_label_name(std::string_view s) {
    if (s.empty() || (s[0] >= '0' && s[0] <= '9') || s.substr(0, 2) == "__") {
        return false;
    }
    for (const char c : s) {
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
              c == '_')) {
            return false;
        }
    }
    return true;
}

std::string_view type_name(MetricType t) {
    switch (t) {
        case MetricType::counter:
            return "counter";
        case MetricType::gauge:
            return "gauge";
        case MetricType::histogram:
            return "histogram";
    }
    return "untyped";
}

[[noreturn]] void misuse(std::string_view name, std::string_view why) {
    throw std::invalid_argument("metric " + std::string{name} + ": " + std::string{why});
}

}  // namespace

std::string escape_label_value(std::string_view value) {
    return escape(value, true);
}

std::string escape_help(std::string_view text) {
    return escape(text, false);
}

std::string format_value(double value) {
    if (std::isnan(value)) {
        return "NaN";
    }
    if (std::isinf(value)) {
        return value > 0 ? "+Inf" : "-Inf";
    }
    std::array<char, 64> buf{};
    const double magnitude = std::fabs(value);
    std::to_chars_result r{};
    if (magnitude < 1e15 && value == std::trunc(value)) {
        // Exact: |value| < 1e15 < 2^63, so the conversion neither rounds nor overflows; -0 is 0.
        r = std::to_chars(buf.data(), buf.data() + buf.size(), static_cast<std::int64_t>(value));
    } else if (magnitude >= 1e-5 && magnitude < 1e21) {
        r = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed);
    } else {
        r = std::to_chars(buf.data(), buf.data() + buf.size(), value,
                          std::chars_format::scientific);
    }
    // 64 bytes hold the longest shortest form (fixed below 1e21: at most 22 digits before the
    // point and 17 significant after 1e-5's four zeros).
    return r.ec == std::errc{} ? std::string(buf.data(), r.ptr) : std::string{"NaN"};
}

void ExpositionWriter::family(std::string_view name, MetricType type, std::string_view help) {
    if (name.substr(0, kPrefix.size()) != kPrefix || name.size() == kPrefix.size() ||
        !is_lower_snake(name) || ends_with(name, "_")) {
        misuse(name, "a name is gyrocal_ and lowercase snake case");
    }
    if ((type == MetricType::counter) != ends_with(name, "_total")) {
        misuse(name, "a counter's name, and only a counter's, ends _total");
    }
    std::vector<std::string> taken{std::string{name}};
    if (type == MetricType::histogram) {
        for (const char* tail : {"_bucket", "_sum", "_count"}) {
            taken.push_back(std::string{name} + tail);
        }
    }
    for (const auto& t : taken) {
        if (names_.count(t) != 0) {
            misuse(t, "already written (a family appears once)");
        }
    }
    names_.insert(taken.begin(), taken.end());
    name_ = std::string{name};
    type_ = type;
    series_.clear();
    out_ += "# HELP " + name_ + " " + escape_help(help) + "\n";
    out_ += "# TYPE " + name_ + " " + std::string{type_name(type)} + "\n";
}

bool ExpositionWriter::new_series(const Labels& labels) {
    if (name_.empty()) {
        misuse("(none)", "a sample before any family");
    }
    std::set<std::string_view> seen;
    std::string key;
    for (const auto& [k, v] : labels) {
        if (!is_label_name(k) || !seen.insert(k).second) {
            misuse(name_, "label '" + k + "' is not a label name, or repeated");
        }
        if (type_ == MetricType::histogram && k == "le") {
            misuse(name_, "a histogram's own label le");
        }
        key += k + '=' + escape_label_value(v) + '\n';  // '\n' is escaped inside, so unambiguous
    }
    return series_.insert(std::move(key)).second;
}

void ExpositionWriter::write_sample(std::string_view name, const Labels& labels,
                                    const std::string* le, std::string_view value) {
    out_ += name;
    if (!labels.empty() || le != nullptr) {
        out_ += '{';
        bool first = true;
        for (const auto& [k, v] : labels) {
            out_ += (first ? "" : ",") + k + "=\"" + escape_label_value(v) + '"';
            first = false;
        }
        if (le != nullptr) {
            out_ += (first ? "le=\"" : ",le=\"") + *le + '"';
        }
        out_ += '}';
    }
    out_ += ' ';
    out_ += value;
    out_ += '\n';
}

bool ExpositionWriter::sample(const Labels& labels, double value) {
    if (!name_.empty() && type_ == MetricType::histogram) {
        misuse(name_, "a plain sample in a histogram");
    }
    if (!new_series(labels)) {
        return false;
    }
    write_sample(name_, labels, nullptr, format_value(value));
    return true;
}

bool ExpositionWriter::histogram(const Labels& labels, std::span<const double> upper_bounds,
                                 std::span<const std::uint64_t> counts, double sum) {
    if (name_.empty() || type_ != MetricType::histogram) {
        misuse(name_, "a histogram sample outside a histogram family");
    }
    if (counts.size() != upper_bounds.size() + 1) {
        misuse(name_, "a count per bound and one for +Inf");
    }
    for (std::size_t i = 0; i < upper_bounds.size(); ++i) {
        if (!std::isfinite(upper_bounds[i]) || (i > 0 && upper_bounds[i] <= upper_bounds[i - 1])) {
            misuse(name_, "bounds finite and strictly increasing");
        }
    }
    if (!new_series(labels)) {
        return false;
    }
    // `le` buckets are cumulative: each counts every observation at or below its bound.
    std::uint64_t cumulative = 0;
    const std::string bucket = name_ + "_bucket";
    for (std::size_t i = 0; i < counts.size(); ++i) {
        cumulative += counts[i];
        const std::string le = i < upper_bounds.size() ? format_value(upper_bounds[i]) : "+Inf";
        write_sample(bucket, labels, &le, std::to_string(cumulative));
    }
    write_sample(name_ + "_sum", labels, nullptr, format_value(sum));
    write_sample(name_ + "_count", labels, nullptr, std::to_string(cumulative));
    return true;
}

}  // namespace gyrocal::metrics
