// The engine's limits (issue 14 items 2 and 3): each attack a hostile user found is refused at
// file:line:column with its limit named, before it overflows the stack or spends the
// machine's memory. Before the limits, 10,000 nested parentheses ended in SIGSEGV; here the
// limits trip before the work blows up (no timing assertions: the machines are shared).
// Fixtures are generated text in a temporary directory; expected lines and columns are worked
// out by hand in the comments.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/expression.hpp"
#include "temp_file.hpp"

namespace gyrocal::engine {
namespace {

using ::testing::HasSubstr;

std::string repeated(const std::string& s, std::size_t n) {
    std::string out;
    out.reserve(s.size() * n);
    for (std::size_t i = 0; i < n; ++i) {
        out += s;
    }
    return out;
}

// 1-based column of the first `token` in line `line` (1-based) of `text`.
int column_of(const std::string& text, int line, const std::string& token) {
    std::istringstream in(text);
    std::string l;
    for (int i = 0; i < line; ++i) {
        std::getline(in, l);
    }
    const std::size_t pos = l.find(token);
    EXPECT_NE(pos, std::string::npos) << "'" << token << "' not in line " << line << ": " << l;
    return static_cast<int>(pos) + 1;
}

class Limits : public ::testing::Test {
  protected:
    CompileResult compile(const std::string& name, const std::string& text) {
        return compile_procedure(dir_.write(name, text), StationLimits{});
    }
    std::string file(const std::string& name) const { return (dir_.path() / name).string(); }

    // The refusal: exactly one error, at file:line:column, naming the limit.
    static void expect_refused(const CompileResult& r, const std::string& file, int line,
                               int column, const std::string& words) {
        ASSERT_EQ(r.errors.size(), 1U) << all(r);
        const Diagnostic& d = r.errors.front();
        EXPECT_EQ(d.where.file, file) << d.describe();
        EXPECT_EQ(d.where.line, line) << d.describe();
        EXPECT_EQ(d.where.column, column) << d.describe();
        EXPECT_THAT(d.message, HasSubstr(words)) << d.describe();
    }
    static std::string all(const CompileResult& r) {
        std::string out;
        for (const auto& d : r.errors) {
            out += d.describe() + "\n";
        }
        return out;
    }

    test::TempDir dir_;
};

TEST_F(Limits, TenThousandNestedParentheses) {
    const std::string expr = repeated("(", 10000) + "1 s" + repeated(")", 10000);
    const CompileResult r =
        compile("t.yaml", "procedure: t\nsteps:\n  - dwell: \"" + expr + "\"\n");
    // Line 3 "  - dwell: \"(((…": the quote at column 12, the expression from column 13.
    expect_refused(r, file("t.yaml"), 3, 13,
                   "expression of 20003 characters, more than the limit of 256");

    // The parser itself, given the text directly, refuses it the same way.
    const Evaluation ev = evaluate(expr, [](std::string_view) { return nullptr; });
    ASSERT_EQ(ev.errors.size(), 1U);
    EXPECT_THAT(ev.errors[0].message, HasSubstr("limit of 256"));
}

TEST_F(Limits, ParenthesesDeeperThanTheLimit) {
    const std::string expr = repeated("(", 65) + "1 s" + repeated(")", 65);  // 133 characters
    const CompileResult r =
        compile("t.yaml", "procedure: t\nsteps:\n  - dwell: \"" + expr + "\"\n");
    // The expression starts at column 13 (above); its 65th '(' is 64 further: column 77.
    expect_refused(r, file("t.yaml"), 3, 77, "nested deeper than the limit of 64 levels");

    // 64 levels are within the limit: 1 s.
    const std::string ok = repeated("(", 64) + "1 s" + repeated(")", 64);
    const Evaluation ev = evaluate(ok, [](std::string_view) { return nullptr; });
    ASSERT_TRUE(ev.errors.empty()) << ev.errors[0].message;
    EXPECT_DOUBLE_EQ(std::get<Quantity>(*ev.value).value, 1.0);

    // Unary minus recurses too: 65 of "- " then "1 s" is 133 characters; the 65th '-' is at
    // offset 2 × 64 = 128.
    const Evaluation minus =
        evaluate(repeated("- ", 65) + "1 s", [](std::string_view) { return nullptr; });
    ASSERT_EQ(minus.errors.size(), 1U);
    EXPECT_EQ(minus.errors[0].offset, 128U);
    EXPECT_THAT(minus.errors[0].message, HasSubstr("limit of 64"));
}

TEST_F(Limits, AliasBomb) {
    std::string text = "procedure: t\na0: &a0 [ { dwell: 1 s } ]\n";
    for (int k = 1; k <= 9; ++k) {
        const std::string item = "{repeat: {count: 1, steps: *a" + std::to_string(k - 1) + "}}";
        text += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [" + item;
        for (int i = 1; i < 9; ++i) {
            text += ", " + item;
        }
        text += "]\n";
    }
    text += "steps: *a9\n";
    ASSERT_LT(text.size(), 4096U);
    const CompileResult r = compile("t.yaml", text);
    expect_refused(r, file("t.yaml"), 7, column_of(text, 7, "*a4"),
                   "the alias *a4 (71344 nodes) expands the document to more than the limit of "
                   "100000 YAML nodes");
}

TEST_F(Limits, AliasInsideItsOwnNode) {
    const CompileResult r = compile("t.yaml", "procedure: t\nsteps: &s [ { run: *s } ]\n");
    // Line 2 "steps: &s [ { run: *s } ]": *s at column 20.
    expect_refused(r, file("t.yaml"), 2, 20, "the alias *s is inside the node it names");
}

TEST_F(Limits, DeepYamlNesting) {
    const std::string text =
        "procedure: t\nsteps: " + repeated("[", 10000) + repeated("]", 10000) + "\n";
    const CompileResult r = compile("t.yaml", text);
    expect_refused(r, file("t.yaml"), 2, 71, "YAML nesting deeper than the limit of 64 levels");

    // The same with mappings: "steps: " then "{a: " 10,000 times; the 64th '{' at
    // 8 + 63 × 4 = 260.
    const CompileResult m = compile(
        "m.yaml", "procedure: t\nsteps: " + repeated("{a: ", 10000) + "1" + repeated("}", 10000));
    expect_refused(m, file("m.yaml"), 2, 260, "nesting deeper than the limit of 64");
}

}  // namespace
}  // namespace gyrocal::engine
