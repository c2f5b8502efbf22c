#include "dcc_writer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "gyrocal/api/text.hpp"

namespace gyrocal::report::dcc {

namespace {

// Refuses what XML 1.0 cannot carry (its Char production), control characters and the
// noncharacters, by the rule every name met at the door (api/text.hpp, issue 30.5): a name
// accepted at `start` is one the DCC can write. Free text keeps its line breaks.
void check_text(std::string_view field, std::string_view s) {
    const auto fault = first_text_fault(s, /*allow_line_breaks=*/true);
    if (!fault) {
        return;
    }
    char buf[112];
    const auto code = static_cast<unsigned>(fault->code);
    switch (fault->kind) {
        case TextFault::Kind::invalid_utf8:
            std::snprintf(buf, sizeof buf,
                          "not UTF-8 (0x%02X: a malformed, overlong or surrogate sequence)", code);
            break;
        case TextFault::Kind::noncharacter:
            std::snprintf(buf, sizeof buf, "U+%04X, a noncharacter, which XML cannot carry", code);
            break;
        case TextFault::Kind::control:
            std::snprintf(buf, sizeof buf,
                          "a control character (U+%04X), which the DCC does not carry", code);
            break;
    }
    throw DccError(std::string{field}, "byte " + std::to_string(fault->byte) + ": " + buf);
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
