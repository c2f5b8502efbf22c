#include "dcc_writer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace gyrocal::report::dcc {

namespace {

[[noreturn]] void refuse(std::string_view field, std::size_t at, const char* what, unsigned value) {
    char buf[96];
    std::snprintf(buf, sizeof buf, what, value);
    throw DccError(std::string{field}, "byte " + std::to_string(at) + ": " + buf);
}

// Refuses what XML 1.0 cannot carry (its Char production) and control characters: the
// decoding is strict (no overlong forms, no surrogates, nothing past U+10FFFF).
void check_text(std::string_view field, std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
        const auto b0 = static_cast<unsigned char>(s[i]);
        std::size_t n = 1;
        char32_t cp = b0;
        if (b0 >= 0x80) {
            if ((b0 & 0xE0U) == 0xC0U) {
                n = 2;
                cp = b0 & 0x1FU;
            } else if ((b0 & 0xF0U) == 0xE0U) {
                n = 3;
                cp = b0 & 0x0FU;
            } else if ((b0 & 0xF8U) == 0xF0U) {
                n = 4;
                cp = b0 & 0x07U;
            } else {
                refuse(field, i, "not UTF-8 (0x%02X cannot begin a character)", b0);
            }
            if (i + n > s.size()) {
                refuse(field, i, "not UTF-8 (0x%02X begins a character the text cuts off)", b0);
            }
            for (std::size_t k = 1; k < n; ++k) {
                const auto b = static_cast<unsigned char>(s[i + k]);
                if ((b & 0xC0U) != 0x80U) {
                    refuse(field, i + k, "not UTF-8 (0x%02X where a continuation byte belongs)", b);
                }
                cp = (cp << 6U) | (b & 0x3FU);
            }
            const char32_t least = n == 2 ? 0x80 : n == 3 ? 0x800 : 0x10000;
            if (cp < least || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
                refuse(field, i,
                       "not UTF-8 (0x%02X begins an overlong form, a surrogate or a code point "
                       "beyond U+10FFFF)",
                       b0);
            }
        }
        if ((cp < 0x20 && cp != 0x09 && cp != 0x0A && cp != 0x0D) || (cp >= 0x7F && cp <= 0x9F)) {
            refuse(field, i, "a control character (U+%04X), which the DCC does not carry",
                   static_cast<unsigned>(cp));
        }
        if (cp == 0xFFFE || cp == 0xFFFF) {
            refuse(field, i, "U+%04X, which is not a character XML can carry",
                   static_cast<unsigned>(cp));
        }
        i += n;
    }
}

}  // namespace

std::string escaped(std::string_view field, std::string_view s) {
    check_text(field, s);
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            case '\r':
                out += "&#13;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

std::string trimmed(std::string_view s) {
    const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (!s.empty() && ws(s.front())) {
        s.remove_prefix(1);
    }
    while (!s.empty() && ws(s.back())) {
        s.remove_suffix(1);
    }
    return std::string{s};
}

std::string or_not_stated(std::string_view s) {
    std::string t = trimmed(s);
    return t.empty() ? std::string{kNotStated} : t;
}

std::string number(std::string_view field, double v, std::chars_format format) {
    if (!std::isfinite(v)) {
        throw DccError(std::string{field}, "not a finite number");
    }
    char buf[64];
    const auto r = format == std::chars_format::general
                       ? std::to_chars(buf, buf + sizeof buf, v)
                       : std::to_chars(buf, buf + sizeof buf, v, format);
    return std::string(buf, r.ptr);
}

std::string coverage_factor(std::string_view field, double k) {
    if (!(k >= 1.0)) {
        throw DccError(std::string{field}, "a coverage factor below 1");
    }
    return number(field, k, std::chars_format::fixed);
}

std::string probability(std::string_view field, double p) {
    if (!(p >= 0.0 && p <= 1.0)) {
        throw DccError(std::string{field}, "a probability outside [0, 1]");
    }
    return number(field, p, std::chars_format::fixed);
}

std::string date(std::string_view field, std::string_view s) {
    const auto digits = [&](std::size_t from, std::size_t n) {
        int v = 0;
        for (std::size_t i = from; i < from + n; ++i) {
            if (s[i] < '0' || s[i] > '9') {
                return -1;
            }
            v = v * 10 + (s[i] - '0');
        }
        return v;
    };
    if (s.size() == 10 && s[4] == '-' && s[7] == '-') {
        const int y = digits(0, 4);
        const int m = digits(5, 2);
        const int d = digits(8, 2);
        if (y >= 0 && m > 0 && d > 0 &&
            std::chrono::year_month_day{std::chrono::year{y},
                                        std::chrono::month{static_cast<unsigned>(m)},
                                        std::chrono::day{static_cast<unsigned>(d)}}
                .ok()) {
            return std::string{s};
        }
    }
    throw DccError(std::string{field}, "\"" + escaped(field, s) + "\" is not a date YYYY-MM-DD");
}

Langs langs_of(Language l) {
    return {l != Language::en, l != Language::zh};
}

void label(Doc& d, std::string_view tag, Label l) {
    d.x.open(tag);
    if (d.langs.zh) {
        d.x.leaf("dcc:content", "label", l.zh, " lang=\"zh\"");
    }
    if (d.langs.en) {
        d.x.leaf("dcc:content", "label", l.en, " lang=\"en\"");
    }
    d.x.close();
}

void text(Doc& d, std::string_view tag, std::string_view field, std::string_view value) {
    d.x.open(tag);
    d.x.leaf("dcc:content", field, value);
    d.x.close();
}

void contact(Doc& d, std::string_view tag, std::string_view field, const std::string& name,
             const std::string& address, bool location_required) {
    d.x.open(tag);
    text(d, "dcc:name", std::string{field} + ".name", or_not_stated(name));
    if (location_required || !trimmed(address).empty()) {
        d.x.open("dcc:location");
        text(d, "dcc:further", std::string{field} + ".address", or_not_stated(address));
        d.x.close();
    }
    d.x.close();
}

void identification(Doc& d, const char* issuer, std::string_view field, const std::string& value,
                    const char* name) {
    d.x.open("dcc:identification");
    d.x.leaf("dcc:issuer", "issuer", issuer);
    d.x.leaf("dcc:value", field, or_not_stated(value));
    text(d, "dcc:name", "label", name);
    d.x.close();
}

}  // namespace gyrocal::report::dcc
