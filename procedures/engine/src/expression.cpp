#include "gyrocal/engine/expression.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

#include "gyrocal/engine/limits.hpp"

namespace gyrocal::engine {

namespace {

bool is_word_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
}
bool is_ident_start(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '_';
}
bool is_ident_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
}
// Characters a unit is written with: letters, %, the UTF-8 bytes of °, ′ and ″.
bool is_unit_char(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) != 0 || c == '%' ||
           static_cast<unsigned char>(c) >= 0x80;
}

// Recursive descent over: expr := term (('+'|'-') term)*; term := unary (('*'|'/') unary)*;
// unary := '-' unary | primary; primary := number [unit] | $name | '(' expr ')'.
// A failed sub-expression yields nullopt ("poisoned") without a second message, so each
// mistake is reported once. The recursion is bounded by kMaxExpressionDepth (issue 14: 10,000
// nested '(' overflowed the stack).
class Parser {
  public:
    Parser(std::string_view text, const VariableLookup& lookup, Evaluation& out)
        : text_(text), lookup_(lookup), out_(out) {}

    std::optional<Quantity> parse_all() {
        auto q = expr();
        skip_space();
        if (pos_ < text_.size() && !failed_syntax_) {
            error(pos_, "unexpected '" + std::string{text_.substr(pos_, 1)} + "'");
            return std::nullopt;
        }
        return q;
    }

  private:
    void skip_space() {
        while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) {
            ++pos_;
        }
    }
    void error(std::size_t at, std::string message) {
        out_.errors.push_back({at, std::move(message)});
    }
    void syntax(std::size_t at, std::string message) {
        if (!failed_syntax_) {
            error(at, std::move(message));
        }
        failed_syntax_ = true;
    }

    std::optional<Quantity> expr() {
        auto left = term();
        while (true) {
            skip_space();
            if (pos_ >= text_.size() || (text_[pos_] != '+' && text_[pos_] != '-')) {
                return left;
            }
            const char op = text_[pos_];
            const std::size_t at = pos_++;
            auto right = term();
            if (!left || !right) {
                left = std::nullopt;
                continue;
            }
            if (!(left->dim == right->dim)) {
                error(at, std::string{"cannot "} + (op == '+' ? "add " : "subtract ") +
                              describe(right->dim) + (op == '+' ? " to " : " from ") +
                              describe(left->dim));
                left = std::nullopt;
                continue;
            }
            left->value = op == '+' ? left->value + right->value : left->value - right->value;
            left->has_unit = left->has_unit || right->has_unit;
        }
    }

    std::optional<Quantity> term() {
        auto left = unary();
        while (true) {
            skip_space();
            if (pos_ >= text_.size() || (text_[pos_] != '*' && text_[pos_] != '/')) {
                return left;
            }
            const char op = text_[pos_];
            const std::size_t at = pos_++;
            auto right = unary();
            if (!left || !right) {
                left = std::nullopt;
                continue;
            }
            if (op == '*') {
                left->value *= right->value;
                left->dim = left->dim * right->dim;
            } else {
                if (right->value == 0.0) {
                    error(at, "division by zero");
                    left = std::nullopt;
                    continue;
                }
                left->value /= right->value;
                left->dim = left->dim / right->dim;
            }
            left->has_unit = left->has_unit || right->has_unit;
        }
    }

    // Counts one level of '(' or unary '-' while it is parsed; false (with the error) at the
    // level beyond kMaxExpressionDepth, which then parses nothing more.
    class Level {
      public:
        Level(Parser& p, std::size_t at) : p_(p) {
            ok_ = ++p_.depth_ <= kMaxExpressionDepth;
            if (!ok_) {
                p_.syntax(at, "expression nested deeper than the limit of " +
                                  std::to_string(kMaxExpressionDepth) + " levels");
            }
        }
        Level(const Level&) = delete;
        Level& operator=(const Level&) = delete;
        ~Level() { --p_.depth_; }
        bool ok() const { return ok_; }

      private:
        Parser& p_;
        bool ok_ = false;
    };

    std::optional<Quantity> unary() {
        skip_space();
        if (pos_ < text_.size() && text_[pos_] == '-') {
            const Level level(*this, pos_++);
            if (!level.ok()) {
                return std::nullopt;
            }
            auto q = unary();
            if (q) {
                q->value = -q->value;
            }
            return q;
        }
        return primary();
    }

    std::optional<Quantity> primary() {
        skip_space();
        if (pos_ >= text_.size()) {
            syntax(pos_, "expected a number, a $variable or '('");
            return std::nullopt;
        }
        const char c = text_[pos_];
        if (c == '(') {
            const std::size_t open = pos_++;
            const Level level(*this, open);
            if (!level.ok()) {
                return std::nullopt;
            }
            auto q = expr();
            skip_space();
            if (pos_ >= text_.size() || text_[pos_] != ')') {
                syntax(open, "unclosed '('");
                return std::nullopt;
            }
            ++pos_;
            return q;
        }
        if (c == '$') {
            const std::size_t at = pos_++;
            const std::size_t start = pos_;
            while (pos_ < text_.size() && is_ident_char(text_[pos_])) {
                ++pos_;
            }
            const std::string_view name = text_.substr(start, pos_ - start);
            if (name.empty() || !is_ident_start(name.front())) {
                syntax(at, "expected a variable name after '$'");
                return std::nullopt;
            }
            const Value* v = lookup_(name);
            if (v == nullptr) {
                error(at, "undefined variable '$" + std::string{name} + "'");
                return std::nullopt;
            }
            if (const auto* q = std::get_if<Quantity>(v)) {
                return *q;
            }
            error(at, "'$" + std::string{name} + "' is the word '" + std::get<std::string>(*v) +
                          "', not a quantity");
            return std::nullopt;
        }
        if (std::isdigit(static_cast<unsigned char>(c)) != 0 || c == '.') {
            const std::size_t start = pos_;
            double v = 0.0;
            const auto [ptr, ec] = std::from_chars(text_.data() + pos_, text_.data() + text_.size(),
                                                   v, std::chars_format::general);
            if (ec != std::errc{} || !std::isfinite(v)) {
                syntax(start, "malformed number");
                return std::nullopt;
            }
            pos_ = static_cast<std::size_t>(ptr - text_.data());
            Quantity q{v, kNumber, false};
            // A unit follows its number after optional spaces: "60 deg/s", "5min".
            std::size_t look = pos_;
            while (look < text_.size() && text_[look] == ' ') {
                ++look;
            }
            if (look < text_.size() && is_unit_char(text_[look])) {
                const std::size_t ustart = look;
                while (look < text_.size() &&
                       (is_unit_char(text_[look]) ||
                        (text_[look] == '/' && look + 1 < text_.size() &&
                         is_unit_char(text_[look + 1])) ||
                        (text_[look] == '^' && look + 1 < text_.size() &&
                         std::isdigit(static_cast<unsigned char>(text_[look + 1])) != 0) ||
                        (look > ustart && text_[look - 1] == '^' &&
                         std::isdigit(static_cast<unsigned char>(text_[look])) != 0))) {
                    ++look;
                }
                const std::string_view name = text_.substr(ustart, look - ustart);
                pos_ = look;
                const auto unit = parse_unit(name);
                if (!unit) {
                    error(ustart, "unknown unit '" + std::string{name} +
                                      "' (known: deg, arcmin, arcsec, rad, s, ms, min, h, "
                                      "degC, %, and quotients such as deg/s)");
                    return std::nullopt;
                }
                q.value *= unit->scale;
                q.dim = unit->dim;
                q.has_unit = true;
            }
            return q;
        }
        syntax(pos_, "unexpected '" + std::string{text_.substr(pos_, 1)} + "'");
        return std::nullopt;
    }

    std::string_view text_;
    const VariableLookup& lookup_;
    Evaluation& out_;
    std::size_t pos_ = 0;
    int depth_ = 0;
    bool failed_syntax_ = false;
};

std::string_view trim(std::string_view s, std::size_t& lead) {
    lead = 0;
    while (lead < s.size() && (s[lead] == ' ' || s[lead] == '\t')) {
        ++lead;
    }
    std::size_t end = s.size();
    while (end > lead && (s[end - 1] == ' ' || s[end - 1] == '\t')) {
        --end;
    }
    return s.substr(lead, end - lead);
}

}  // namespace

Evaluation evaluate(std::string_view text, const VariableLookup& lookup) {
    Evaluation out;
    std::size_t lead = 0;
    const std::string_view t = trim(text, lead);
    if (t.empty()) {
        out.errors.push_back({0, "empty value"});
        return out;
    }
    if (t.size() > kMaxExpressionLength) {
        out.errors.push_back({lead, "expression of " + std::to_string(t.size()) +
                                        " characters, more than the limit of " +
                                        std::to_string(kMaxExpressionLength)});
        return out;
    }
    // A single word is a word value ("up", "max", "E").
    if (is_ident_start(t.front())) {
        bool word = true;
        for (const char c : t) {
            word = word && is_word_char(c);
        }
        if (word && !parse_unit(t)) {
            out.value = std::string{t};
            return out;
        }
    }
    // A single $variable may be a word too.
    if (t.front() == '$') {
        bool plain = t.size() > 1 && is_ident_start(t[1]);
        for (std::size_t i = 1; i < t.size(); ++i) {
            plain = plain && is_ident_char(t[i]);
        }
        if (plain) {
            if (const Value* v = lookup(t.substr(1))) {
                out.value = *v;
            } else {
                out.errors.push_back(
                    {lead, "undefined variable '$" + std::string{t.substr(1)} + "'"});
            }
            return out;
        }
    }
    Parser parser(t, lookup, out);
    auto q = parser.parse_all();
    for (auto& e : out.errors) {
        e.offset += lead;
    }
    if (q && out.errors.empty()) {
        out.value = *q;
    }
    return out;
}

}  // namespace gyrocal::engine
