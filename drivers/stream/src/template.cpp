#include "gyrocal/drivers/stream/template.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace gyrocal::drivers::stream {

namespace {

Error bad(std::string_view text, std::size_t at, const std::string& what) {
    return make_error(Errc::invalid_argument, "'" + std::string{text} + "' at character " +
                                                  std::to_string(at + 1) + ": " + what);
}

bool is_name_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

bool is_name_char(char c) {
    return is_name_start(c) || (c >= '0' && c <= '9');
}

bool valid_name(std::string_view s) {
    if (s.empty() || s.size() > 32 || !is_name_start(s.front())) {
        return false;
    }
    for (char c : s) {
        if (!is_name_char(c)) {
            return false;
        }
    }
    return true;
}

bool is_digit(char c) {
    return c >= '0' && c <= '9';
}

std::vector<std::string_view> split_colons(std::string_view s) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    while (true) {
        const auto colon = s.find(':', start);
        if (colon == std::string_view::npos) {
            out.push_back(s.substr(start));
            return out;
        }
        out.push_back(s.substr(start, colon - start));
        start = colon + 1;
    }
}

// One printf conversion: %[flags][width][.precision]conv, at most two digits each.
std::optional<char> printf_conversion(std::string_view f, std::string_view allowed) {
    std::size_t i = 0;
    if (f.size() < 2 || f[i++] != '%') {
        return std::nullopt;
    }
    while (i < f.size() && std::string_view{"-+ #0"}.find(f[i]) != std::string_view::npos) {
        ++i;
    }
    for (int n = 0; i < f.size() && is_digit(f[i]); ++i) {
        if (++n > 2) {
            return std::nullopt;
        }
    }
    if (i < f.size() && f[i] == '.') {
        ++i;
        for (int n = 0; i < f.size() && is_digit(f[i]); ++i) {
            if (++n > 2) {
                return std::nullopt;
            }
        }
    }
    if (i + 1 != f.size() || allowed.find(f[i]) == std::string_view::npos) {
        return std::nullopt;
    }
    return f[i];
}

bool is_space(char c) {
    return c == ' ' || c == '\t';
}

// The literal and braced parts of a template or pattern, with `{{` / `}}` unescaped; calls
// `on_field(inner, at)` for each braced part.
template <class OnLiteral, class OnField>
Result<void> scan(std::string_view text, OnLiteral&& on_literal, OnField&& on_field) {
    if (text.size() > kMaxTemplateBytes) {
        return bad(text, kMaxTemplateBytes,
                   "longer than " + std::to_string(kMaxTemplateBytes) + " characters");
    }
    std::string literal;
    std::size_t fields = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (c == '{' && i + 1 < text.size() && text[i + 1] == '{') {
            literal += '{';
            ++i;
        } else if (c == '}' && i + 1 < text.size() && text[i + 1] == '}') {
            literal += '}';
            ++i;
        } else if (c == '}') {
            return bad(text, i, "a '}' without its '{' (write '}}' for a brace)");
        } else if (c == '{') {
            const auto end = text.find('}', i);
            if (end == std::string_view::npos) {
                return bad(text, i, "a '{' without its '}'");
            }
            if (++fields > kMaxPlaceholders) {
                return bad(text, i, "more than " + std::to_string(kMaxPlaceholders) + " fields");
            }
            if (!literal.empty()) {
                on_literal(std::move(literal));
                literal.clear();
            }
            if (auto r = on_field(text.substr(i + 1, end - i - 1), i); !r) {
                return r;
            }
            i = end;
        } else {
            literal += c;
        }
    }
    if (!literal.empty()) {
        on_literal(std::move(literal));
    }
    return {};
}

bool integer_conversion(char c) {
    return c == 'd' || c == 'u' || c == 'x' || c == 'X';
}

}  // namespace

std::optional<double> parse_unit(std::string_view unit) {
    if (unit == "deg") {
        return 1.0;
    }
    if (unit == "mdeg") {
        return 1e3;
    }
    if (unit == "udeg") {
        return 1e6;
    }
    if (unit == "arcsec") {
        return 3600.0;
    }
    if (unit == "rad") {
        return std::numbers::pi / 180.0;
    }
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(unit.data(), unit.data() + unit.size(), v);
    if (ec != std::errc{} || ptr != unit.data() + unit.size() || !std::isfinite(v) || v <= 0.0 ||
        v > 1e12) {
        return std::nullopt;
    }
    return v;
}

Result<CommandTemplate> compile_command(std::string_view text) {
    CommandTemplate t;
    t.source = std::string{text};
    auto r = scan(
        text, [&](std::string s) { t.parts.emplace_back(Literal{std::move(s)}); },
        [&](std::string_view inner, std::size_t at) -> Result<void> {
            const auto pieces = split_colons(inner);
            if (pieces.size() < 2 || pieces.size() > 3 || !valid_name(pieces[0])) {
                return bad(text, at, "a placeholder is {name:FORMAT} or {name:FORMAT:UNIT}");
            }
            Placeholder p;
            p.name = std::string{pieces[0]};
            p.format = std::string{pieces[1]};
            const auto conv = printf_conversion(pieces[1], "duxXfeEgGs");
            if (!conv) {
                return bad(
                    text, at,
                    "'" + p.format + "' is not one printf conversion (%d %u %x %X %f %e %g %s)");
            }
            p.conversion = *conv;
            if (pieces.size() == 3) {
                const auto scale = parse_unit(pieces[2]);
                if (!scale || p.conversion == 's') {
                    return bad(text, at,
                               "unit '" + std::string{pieces[2]} +
                                   "' is not deg, mdeg, udeg, arcsec, rad or a positive number "
                                   "(and a %s takes none)");
                }
                p.scale = *scale;
            }
            t.parts.emplace_back(std::move(p));
            return {};
        });
    if (!r) {
        return r.error();
    }
    return t;
}

Result<std::string> format_command(const CommandTemplate& t, const Values& args) {
    std::string out;
    for (const auto& part : t.parts) {
        if (const auto* lit = std::get_if<Literal>(&part)) {
            out += lit->text;
            continue;
        }
        const auto& p = std::get<Placeholder>(part);
        const auto it = args.find(p.name);
        if (it == args.end()) {
            return make_error(Errc::invalid_argument,
                              "'" + t.source + "': no argument '" + p.name + "' here");
        }
        char buf[128];
        int n = 0;
        if (p.conversion == 's') {
            const auto* s = std::get_if<std::string>(&it->second);
            if (s == nullptr) {
                return make_error(Errc::invalid_argument,
                                  "'" + t.source + "': '" + p.name + "' is a number, not a word");
            }
            n = std::snprintf(buf, sizeof buf, p.format.c_str(), s->c_str());
        } else {
            double v = 0.0;
            if (const auto* d = std::get_if<double>(&it->second)) {
                v = *d;
            } else if (const auto* i = std::get_if<std::int64_t>(&it->second)) {
                v = static_cast<double>(*i);
            } else {
                return make_error(Errc::invalid_argument,
                                  "'" + t.source + "': '" + p.name + "' is a word, not a number");
            }
            v *= p.scale;
            if (!std::isfinite(v) || std::fabs(v) > 9e15) {
                return make_error(Errc::invalid_argument,
                                  "'" + t.source + "': '" + p.name + "' is out of range");
            }
            if (integer_conversion(p.conversion)) {
                std::string f = p.format;
                f.insert(f.size() - 1, "ll");
                const long long iv = std::llround(v);
                if (p.conversion == 'd') {
                    n = std::snprintf(buf, sizeof buf, f.c_str(), iv);
                } else {
                    n = std::snprintf(buf, sizeof buf, f.c_str(),
                                      static_cast<unsigned long long>(iv));
                }
            } else {
                n = std::snprintf(buf, sizeof buf, p.format.c_str(), v);
            }
        }
        if (n < 0 || static_cast<std::size_t>(n) >= sizeof buf) {
            return make_error(Errc::invalid_argument,
                              "'" + t.source + "': '" + p.name + "' does not fit its format");
        }
        out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
}

Result<ReplyPattern> compile_reply(std::string_view text) {
    ReplyPattern p;
    p.source = std::string{text};
    auto r = scan(
        text, [&](std::string s) { p.parts.emplace_back(Literal{std::move(s)}); },
        [&](std::string_view inner, std::size_t at) -> Result<void> {
            const auto pieces = split_colons(inner);
            if (pieces.size() < 2 || pieces.size() > 3 || !valid_name(pieces[0])) {
                return bad(text, at, "a field is {name:TYPE} or {name:TYPE:UNIT}");
            }
            if (!p.parts.empty() && std::holds_alternative<Field>(p.parts.back()) &&
                std::get<Field>(p.parts.back()).type == FieldType::rest) {
                return bad(text, at, "nothing can follow a 'rest' field");
            }
            Field f;
            f.name = std::string{pieces[0]};
            std::string_view type = pieces[1];
            std::size_t digits = 0;
            while (digits < type.size() && is_digit(type[digits])) {
                ++digits;
            }
            if (digits > 0) {
                unsigned w = 0;
                std::from_chars(type.data(), type.data() + digits, w);
                if (digits > 2 || w == 0 || w > 64) {
                    return bad(text, at, "a field's width is 1 to 64");
                }
                f.width = w;
            }
            type.remove_prefix(digits);
            if (type == "f") {
                f.type = FieldType::real;
            } else if (type == "d") {
                f.type = FieldType::integer;
            } else if (type == "x") {
                f.type = FieldType::hex;
            } else if (type == "s") {
                f.type = FieldType::word;
            } else if (type == "rest" && digits == 0) {
                f.type = FieldType::rest;
            } else if (type == "c" && digits == 0) {
                f.type = FieldType::byte;
            } else {
                return bad(text, at,
                           "type '" + std::string{pieces[1]} +
                               "' is not [width]f, [width]d, [width]x, [width]s, c or rest");
            }
            if (pieces.size() == 3) {
                const auto scale = parse_unit(pieces[2]);
                if (!scale || f.type == FieldType::word || f.type == FieldType::rest ||
                    f.type == FieldType::byte) {
                    return bad(text, at,
                               "unit '" + std::string{pieces[2]} +
                                   "' is not deg, mdeg, udeg, arcsec, rad or a positive number "
                                   "(and a word or a byte takes none)");
                }
                f.scale = *scale;
            }
            p.parts.emplace_back(std::move(f));
            return {};
        });
    if (!r) {
        return r.error();
    }
    return p;
}

namespace {

// Parses one field at the front of `s`; returns the characters it took (0: no match, except
// for a rest field, which may be empty).
std::size_t take_field(const Field& f, std::string_view s, char stop, Value& out) {
    std::string_view text = s;
    if (f.width > 0) {
        if (s.size() < f.width) {
            return 0;
        }
        text = s.substr(0, f.width);
    }
    if (f.type == FieldType::rest) {
        out = std::string{s};
        return s.size();
    }
    if (f.type == FieldType::byte) {
        // One byte, any value, as its number: PI's #7 answers 0xB1 (ready) or 0xB0.
        if (s.empty()) {
            return 0;
        }
        out = std::int64_t{static_cast<unsigned char>(s.front())};
        return 1;
    }
    if (f.type == FieldType::word) {
        std::size_t n = 0;
        if (f.width > 0) {
            n = f.width;
        } else {
            while (n < text.size() && !is_space(text[n]) && text[n] != stop) {
                ++n;
            }
        }
        if (n == 0) {
            return 0;
        }
        for (std::size_t i = 0; i < n; ++i) {
            const auto b = static_cast<unsigned char>(text[i]);
            if (b < 0x20 || b > 0x7E) {
                return 0;
            }
        }
        out = std::string{text.substr(0, n)};
        return n;
    }
    // Numbers: a fixed width may be padded with spaces on the left.
    std::size_t lead = 0;
    if (f.width > 0) {
        while (lead < text.size() && text[lead] == ' ') {
            ++lead;
        }
    }
    std::string_view num = text.substr(lead);
    std::size_t plus = 0;
    if (!num.empty() && num.front() == '+' && f.type != FieldType::hex) {
        plus = 1;
        num.remove_prefix(1);
    }
    if (num.empty() || num.front() == '+' || (plus == 1 && num.front() == '-')) {
        return 0;
    }
    const char* first = num.data();
    const char* last = num.data() + num.size();
    std::size_t used = 0;
    if (f.type == FieldType::real) {
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(first, last, v);
        if (ec != std::errc{} || !std::isfinite(v)) {
            return 0;
        }
        used = static_cast<std::size_t>(ptr - first);
        out = v / f.scale;
    } else if (f.type == FieldType::integer) {
        std::int64_t v = 0;
        const auto [ptr, ec] = std::from_chars(first, last, v, 10);
        if (ec != std::errc{}) {
            return 0;
        }
        used = static_cast<std::size_t>(ptr - first);
        out = f.scale == 1.0 ? Value{v} : Value{static_cast<double>(v) / f.scale};
    } else {
        if (num.front() == '-') {
            return 0;
        }
        std::uint64_t v = 0;
        const auto [ptr, ec] = std::from_chars(first, last, v, 16);
        if (ec != std::errc{}) {
            return 0;
        }
        used = static_cast<std::size_t>(ptr - first);
        out = f.scale == 1.0 ? Value{static_cast<std::int64_t>(v)}
                             : Value{static_cast<double>(v) / f.scale};
    }
    const std::size_t total = lead + plus + used;
    if (f.width > 0 && total != f.width) {
        return 0;
    }
    return total;
}

}  // namespace

std::optional<Values> match_reply(const ReplyPattern& p, std::string_view line) {
    if (line.size() > kMaxLineBytes) {
        return std::nullopt;
    }
    Values values;
    std::size_t at = 0;
    for (std::size_t k = 0; k < p.parts.size(); ++k) {
        const auto& part = p.parts[k];
        if (const auto* lit = std::get_if<Literal>(&part)) {
            for (std::size_t i = 0; i < lit->text.size(); ++i) {
                const char c = lit->text[i];
                if (c == ' ') {
                    // "ERR {error:d} {text:rest}" also matches "ERR 1": a rest field after
                    // the blank may be empty. The blank's place is by index: the address of a
                    // loop copy of the character is never that of the string's last one.
                    const bool rest_follows =
                        i + 1 == lit->text.size() && k + 2 == p.parts.size() &&
                        std::get<Field>(p.parts[k + 1]).type == FieldType::rest;
                    if (at == line.size() && rest_follows) {
                        continue;
                    }
                    if (at >= line.size() || !is_space(line[at])) {
                        return std::nullopt;
                    }
                    while (at < line.size() && is_space(line[at])) {
                        ++at;
                    }
                } else if (at < line.size() && line[at] == c) {
                    ++at;
                } else {
                    return std::nullopt;
                }
            }
            continue;
        }
        const auto& f = std::get<Field>(part);
        char stop = '\0';
        if (k + 1 < p.parts.size()) {
            if (const auto* next = std::get_if<Literal>(&p.parts[k + 1]); next != nullptr) {
                stop = next->text.front();
            }
        }
        Value v;
        const std::size_t n = take_field(f, line.substr(at), stop, v);
        if (n == 0 && f.type != FieldType::rest) {
            return std::nullopt;
        }
        at += n;
        if (f.name != "_") {
            values[f.name] = std::move(v);
        }
    }
    while (at < line.size() && is_space(line[at])) {
        ++at;  // trailing blanks are padding, not a different reply
    }
    if (at != line.size()) {
        return std::nullopt;
    }
    return values;
}

std::optional<ChecksumType> parse_checksum_type(std::string_view word) {
    if (word == "none") {
        return ChecksumType::none;
    }
    if (word == "sum") {
        return ChecksumType::sum;
    }
    if (word == "xor") {
        return ChecksumType::xor8;
    }
    if (word == "crc16") {
        return ChecksumType::crc16;
    }
    return std::nullopt;
}

std::uint32_t checksum_of(ChecksumType type, std::string_view payload) {
    std::uint32_t v = 0;
    switch (type) {
        case ChecksumType::none:
            return 0;
        case ChecksumType::sum:
            for (char c : payload) {
                v = (v + static_cast<unsigned char>(c)) & 0xFFU;
            }
            return v;
        case ChecksumType::xor8:
            for (char c : payload) {
                v ^= static_cast<unsigned char>(c);
            }
            return v;
        case ChecksumType::crc16: {
            // CRC-16/MODBUS: reflected 0x8005, init 0xFFFF; check value of "123456789" 0x4B37.
            std::uint32_t crc = 0xFFFFU;
            for (char c : payload) {
                crc ^= static_cast<unsigned char>(c);
                for (int b = 0; b < 8; ++b) {
                    crc = (crc & 1U) != 0 ? (crc >> 1) ^ 0xA001U : crc >> 1;
                }
            }
            return crc;
        }
    }
    return 0;
}

std::string append_checksum(const Checksum& c, std::string_view payload) {
    std::string out{payload};
    if (c.type == ChecksumType::none) {
        return out;
    }
    char buf[64];
    const int n = std::snprintf(buf, sizeof buf, c.format.c_str(),
                                static_cast<unsigned>(checksum_of(c.type, payload)));
    if (n > 0 && static_cast<std::size_t>(n) < sizeof buf) {
        out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
}

ChecksumCheck check_checksum(const Checksum& c, std::string_view line, std::string& payload) {
    if (c.type == ChecksumType::none) {
        payload = std::string{line};
        return ChecksumCheck::ok;
    }
    // The written checksum's length is fixed (the format has a width, checked at parse):
    // format 0 to learn it, and the positions of its digits.
    char zero[64];
    const int n = std::snprintf(zero, sizeof zero, c.format.c_str(), 0U);
    if (n <= 0 || static_cast<std::size_t>(n) >= sizeof zero ||
        line.size() < static_cast<std::size_t>(n)) {
        return ChecksumCheck::unshaped;
    }
    const std::size_t len = static_cast<std::size_t>(n);
    const std::string_view body = line.substr(0, line.size() - len);
    const std::string_view tail = line.substr(line.size() - len);
    // The conversion's letter, wherever it stands: literal text may follow it ("<%02X>").
    std::size_t k = c.format.find('%') + 1;
    while (k < c.format.size() && is_digit(c.format[k])) {
        ++k;
    }
    const char conv = k < c.format.size() ? c.format[k] : 'u';
    const bool hex = conv == 'x' || conv == 'X';
    for (std::size_t i = 0; i < len; ++i) {
        const char z = zero[i];
        const char t = tail[i];
        if (z == '0' || z == ' ') {
            const bool digit =
                is_digit(t) || (hex && ((t >= 'a' && t <= 'f') || (t >= 'A' && t <= 'F')));
            if (!digit && !(z == ' ' && t == ' ')) {
                return ChecksumCheck::unshaped;
            }
        } else if (z != t) {
            return ChecksumCheck::unshaped;
        }
    }
    for (char ch : body) {
        const auto b = static_cast<unsigned char>(ch);
        if (b < 0x20 || b > 0x7E) {
            return ChecksumCheck::unshaped;
        }
    }
    std::string written;
    for (std::size_t i = 0; i < len; ++i) {
        if (zero[i] == '0' || zero[i] == ' ') {
            written += tail[i];
        }
    }
    std::size_t lead = 0;
    while (lead < written.size() && written[lead] == ' ') {
        ++lead;
    }
    std::uint32_t v = 0;
    const auto [ptr, ec] =
        std::from_chars(written.data() + lead, written.data() + written.size(), v, hex ? 16 : 10);
    if (ec != std::errc{} || ptr != written.data() + written.size()) {
        return ChecksumCheck::unshaped;
    }
    if (v != checksum_of(c.type, body)) {
        return ChecksumCheck::bad;
    }
    payload = std::string{body};
    return ChecksumCheck::ok;
}

std::string visible(std::string_view bytes) {
    std::string out;
    for (char ch : bytes) {
        const auto b = static_cast<unsigned char>(ch);
        if (ch == '\r') {
            out += "\\r";
        } else if (ch == '\n') {
            out += "\\n";
        } else if (ch == '\\') {
            out += "\\\\";
        } else if (b < 0x20 || b > 0x7E) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", b);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out;
}

}  // namespace gyrocal::drivers::stream
