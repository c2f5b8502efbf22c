// The engine's limits (issue 14 items 2 and 3): each attack a hostile user found is refused at
// file:line:column with its limit named, before it overflows the stack or spends the
// machine's memory. Before the limits, the parentheses and the include chain ended in SIGSEGV
// and the plan bombs ran for minutes into bad_alloc; here the limits trip before the work
// blows up (no timing assertions: the machines are shared). Fixtures are generated text in a
// temporary directory; expected lines and columns are worked out by hand in the comments.

#include "gyrocal/engine/limits.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/engine/expression.hpp"
#include "gyrocal/station/station.hpp"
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

// 10,000 '(' around "1 s": 20,003 characters, refused by the length limit before any parsing.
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

// Within the length limit, the depth limit: the 65th '(' (offset 64) is refused, once.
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

// c0 → c1 → … → c1999: c16.yaml's include of c17 would be the 17th level below c0.
TEST_F(Limits, IncludeChainTwoThousandFilesDeep) {
    for (int i = 1; i < 2000; ++i) {
        dir_.write("c" + std::to_string(i) + ".yaml",
                   "procedure: c\nsteps:\n  - include: c" + std::to_string(i + 1) + ".yaml\n");
    }
    dir_.write("c2000.yaml", "procedure: c\nsteps:\n  - dwell: 1 s\n");
    const CompileResult r = compile("c0.yaml", "procedure: c\nsteps:\n  - include: c1.yaml\n");
    // Line 3 "  - include: c17.yaml": the file name at column 14.
    expect_refused(r, file("c16.yaml"), 3, 14,
                   "includes nested deeper than the limit of 16 below c0.yaml");
    EXPECT_EQ(r.plan.files.size(), 17U);  // c0 … c16, none beyond
}

// d0 includes d1 twice, d1 includes d2 twice, … d25 includes d26 twice: 2^26 compiles of d26.
// Depth first, the first path reaches d16's first include (of d17) at the 17th level, and the
// compile stops there: no second path is tried.
TEST_F(Limits, IncludeDiamondTwentySixLevels) {
    for (int i = 0; i < 26; ++i) {
        const std::string next = "d" + std::to_string(i + 1) + ".yaml";
        dir_.write("d" + std::to_string(i) + ".yaml",
                   "procedure: d\nsteps:\n  - include: " + next + "\n  - include: " + next + "\n");
    }
    dir_.write("d26.yaml", "procedure: d\nsteps:\n  - dwell: 1 s\n");
    const CompileResult r = compile_procedure(file("d0.yaml"), StationLimits{});
    expect_refused(r, file("d16.yaml"), 3, 14, "nested deeper than the limit of 16");
    EXPECT_EQ(r.plan.files.size(), 17U);
}

// Within the depth limit, the count: 1001 includes of one file in a list, the 1001st (line
// 1003, after "procedure" and "steps") refused.
TEST_F(Limits, MoreIncludesThanTheLimit) {
    dir_.write("leaf.yaml", "procedure: leaf\nsteps:\n  - prompt: leaf\n");
    const CompileResult r =
        compile("wide.yaml", "procedure: wide\nsteps:\n" +
                                 repeated("  - include: leaf.yaml\n", kMaxIncludes + 1));
    expect_refused(r, file("wide.yaml"), 1003, 14, "more than the limit of 1000 includes");
    EXPECT_EQ(r.plan.ops.size(), 1000U);  // one prompt per include compiled
}

// Four includes of a file just under 1 MiB and the top file fit in 4 MiB of source; the
// fifth include does not, and is refused at its line (7: "procedure", "steps", then the
// fifth "  - include:" line) with the total's limit.
TEST_F(Limits, MoreSourceThanTheLimit) {
    const std::string head = "procedure: big\nsteps:\n  - prompt: big\n";
    const std::string comment = "# " + repeated("x", 97) + "\n";  // 100 bytes
    std::string big = head;
    while (big.size() + comment.size() <= kMaxYamlFileBytes - 100) {
        big += comment;
    }
    dir_.write("big.yaml", big);
    const std::string top = "procedure: top\nsteps:\n" + repeated("  - include: big.yaml\n", 5);
    // By hand: top 22 + 5 × 22 = 132 bytes, + 4 × big (≤ 1 MiB − 100) ≤ 4 MiB − 268; a fifth
    // passes 4 MiB since big > 1 MiB − 200 and 132 + 5 × (1 MiB − 200) > 4 MiB.
    ASSERT_EQ(top.size(), 132U);
    ASSERT_GT(big.size(), kMaxYamlFileBytes - 200);
    const CompileResult r = compile("top.yaml", top);
    expect_refused(r, file("top.yaml"), 7, 5, "more than the limit of 4 MiB of source");
    EXPECT_EQ(r.plan.ops.size(), 4U);
}

// 10^5 × 10^5 dwells: the inner repeat compiles its 10^5 operations (within the limit), then
// the outer one multiplies its first iteration by its count, 10^5 × 10^5 = 10^10, and stops.
TEST_F(Limits, RepeatsOfTenToTheFiveSquared) {
    const std::string text = R"(procedure: t
steps:
  - repeat:
      count: 100000
      steps:
        - repeat: { count: 100000, steps: [ { dwell: 1 s } ] }
)";
    const CompileResult r = compile("t.yaml", text);
    expect_refused(r, file("t.yaml"), 3, 5,
                   "the plan would have 10000000000 operations, more than the limit of 100000");
    EXPECT_EQ(r.errors[0].field, "steps[0].repeat");
    EXPECT_LE(r.plan.ops.size(), kMaxOperations);
}

// 1000³: the innermost repeat gives 1000 dwells; the middle one's first iteration × 1000 is
// 10^6 operations, refused at the middle repeat (line 6, column 11).
TEST_F(Limits, RepeatsOfAThousandCubed) {
    const std::string text = R"(procedure: t
steps:
  - repeat:
      count: 1000
      steps:
        - repeat:
            count: 1000
            steps:
              - repeat: { count: 1000, steps: [ { dwell: 1 s } ] }
)";
    const CompileResult r = compile("t.yaml", text);
    expect_refused(r, file("t.yaml"), 6, 11, "the plan would have 1000000 operations");
    EXPECT_EQ(r.plan.ops.size(), 1000U);
}

// Eight dwells of 24 h: the first iteration × 8 = 691200 s, beyond a week (604800 s).
TEST_F(Limits, MoreStationTimeThanTheLimit) {
    const CompileResult r = compile("t.yaml", R"(procedure: t
steps:
  - repeat: { count: 8, steps: [ { dwell: 24 h } ] }
)");
    expect_refused(r, file("t.yaml"), 3, 5,
                   "the plan would take 691200 s of station time, more than the limit of 604800 s");
}

// 1000 prompts of 200,000 characters are 1000 operations but 200 MB: the first iteration, an
// op (sizeof(Op)) with its file name and its text, times 1000 is beyond 64 MiB.
TEST_F(Limits, MorePlanMemoryThanTheLimit) {
    const CompileResult r = compile("t.yaml",
                                    "procedure: t\nsteps:\n  - repeat:\n      count: 1000\n"
                                    "      steps:\n        - prompt: \"" +
                                        std::string(200000, 'x') + "\"\n");
    const std::size_t bytes = 1000 * (sizeof(Op) + file("t.yaml").size() + 200000);
    expect_refused(r, file("t.yaml"), 3, 5,
                   "the plan would take " + std::to_string(bytes) +
                       " bytes of memory, more than the limit of 64 MiB");
    EXPECT_EQ(r.plan.ops.size(), 1U);
}

// A loop whose steps give no operations still costs a walk per iteration: 10^5 × 10^5 walks
// of a wrong step are refused by the node-visit budget, the mistake reported once as well.
TEST_F(Limits, LoopsOverWrongStepsAreBounded) {
    const std::string text = R"(procedure: t
steps:
  - repeat:
      count: 100000
      steps:
        - repeat: { count: 100000, steps: [ { dwell: 1 deg } ] }
)";
    const CompileResult r = compile("t.yaml", text);
    ASSERT_EQ(r.errors.size(), 2U) << all(r);
    EXPECT_THAT(r.errors[0].message, HasSubstr("expected a time"));
    EXPECT_EQ(r.errors[1].where.line, 3);
    EXPECT_THAT(r.errors[1].message, HasSubstr("YAML nodes, more than the limit of 1000000"));
}

// A 3 KB alias bomb: a0 one dwell step, a_k 9 repeats of a_(k−1), up to a9: expanded, 9^9 =
// 387 million dwells for the compiler to walk. Expanded sizes (a sequence or mapping counts
// itself): a0 = [ { dwell: 1 s } ] is 4 nodes; a_k = 1 + 9 × (6 + a_(k−1)) (each item is a
// mapping, `repeat`, a mapping, `count`, `1`, `steps` and the alias): 91, 874, 7921, 71344.
// The document through line 6 (a4) is the root 1 + procedure: t 2 + a0 1+4 + a1 1+91 + a2
// 1+874 + a3 1+7921 + a4 1+71344 = 80242 nodes; line 7 adds its key and sequence (80244), the
// first item's six nodes (80250) and its *a4 (71344): 151594 > 100000 at that *a4.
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

// yaml-cpp lets an alias name the node it is in, a cycle: a walk of it never ends.
TEST_F(Limits, AliasInsideItsOwnNode) {
    const CompileResult r = compile("t.yaml", "procedure: t\nsteps: &s [ { run: *s } ]\n");
    // Line 2 "steps: &s [ { run: *s } ]": *s at column 20.
    expect_refused(r, file("t.yaml"), 2, 20, "the alias *s is inside the node it names");
}

// The include is refused at its step; the file is opened without blocking and not read.
TEST_F(Limits, IncludeDevZero) {
    const CompileResult r = compile("t.yaml", "procedure: t\nsteps:\n  - include: /dev/zero\n");
    expect_refused(r, file("t.yaml"), 3, 5,
                   "cannot open procedure file /dev/zero: not a regular file (a character device)");
}

// 50 MB of "  - dwell: 1 s" (15 bytes a line after 22 bytes of header; 3333333 lines, 22 +
// 49999995 = 50000017 bytes): read up to the 1 MiB limit and refused at the first byte beyond
// it, offset 1048576: 1048554 bytes into the steps is 69903 whole lines and 9 bytes, so line
// 2 + 69903 + 1 = 69906, column 10.
TEST_F(Limits, FiftyMegabytesOfSteps) {
    const std::string head = "procedure: big\nsteps:\n";
    const std::string line = "  - dwell: 1 s\n";
    ASSERT_EQ(head.size(), 22U);
    ASSERT_EQ(line.size(), 15U);
    {
        std::ofstream out(file("big.yaml"), std::ios::binary);
        out << head;
        const std::string chunk = repeated(line, 1000);
        for (int i = 0; i < 3333; ++i) {
            out << chunk;
        }
        out << repeated(line, 333);
    }
    const CompileResult r = compile_procedure(file("big.yaml"), StationLimits{});
    expect_refused(r, file("big.yaml"), 69906, 10,
                   "the file is 50000017 bytes, more than the limit of 1048576 bytes (1 MiB)");
}

// One step is at most a day: `dwell: 1e15 s` was accepted (31.7 million years).
TEST_F(Limits, StepLongerThanADay) {
    const std::string text = R"(procedure: t
steps:
  - dwell: 1e15 s
  - run:
      - move_to: { angle: 360 deg, rate: 0.001 deg/s, max_time: 48 h }
  - run:
      - move_to: { angle: 30 deg, rate: 60 deg/s }
      - sample: { item: E, point: 30 deg, average: 25 h, max_delay: 30 s }
)";
    const CompileResult r = compile("t.yaml", text);
    ASSERT_EQ(r.errors.size(), 4U) << all(r);
    // "  - dwell: 1e15 s": the value at column 12.
    EXPECT_EQ(r.errors[0].describe(),
              file("t.yaml") +
                  ":3:12: steps[0].dwell: dwell 1e+15 s is longer than the limit of 86400 s (24 "
                  "h) for one step");
    // 48 h = 172800 s.
    EXPECT_EQ(r.errors[1].where.line, 5);
    EXPECT_EQ(r.errors[1].where.column, column_of(text, 5, "48 h"));
    EXPECT_THAT(r.errors[1].message, HasSubstr("max_time 172800 s is longer than the limit"));
    // 360° at 0.001 °/s: 360000 s (and 8 µs of ramps), at the move's mapping.
    EXPECT_EQ(r.errors[2].where.line, 5);
    EXPECT_EQ(r.errors[2].where.column, column_of(text, 5, "{"));
    EXPECT_THAT(r.errors[2].message, HasSubstr("the move takes 360000"));
    // 25 h = 90000 s.
    EXPECT_EQ(r.errors[3].where.line, 8);
    EXPECT_EQ(r.errors[3].where.column, column_of(text, 8, "25 h"));
    EXPECT_THAT(r.errors[3].message, HasSubstr("average 90000 s is longer than the limit"));
}

// 10,000 '[' as the steps: refused at the 65th level of nesting. The root mapping is level 1,
// "steps: " puts the first '[' (level 2) at column 8, so the 64th '[' (level 65) is at 71.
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

// The limits leave room: the top file and 16 includes below it, each nesting repeats about as
// deep as the YAML limit allows, compile without error: 17 × 19 = 323 loops deep on the stack.
// Each repeat is 3 levels ('[', '{repeat:', '{count:'): the root and 19 repeats are 58, then
// the innermost list 59, and in n16 a run 60, its list 61, a step 62 and its mapping 63.
TEST_F(Limits, TheDeepestProcedureWithinTheLimitsCompiles) {
    const auto nest = [](const std::string& inner) {
        std::string open;
        std::string close;
        for (int i = 0; i < 19; ++i) {
            open += "[{repeat: {count: 1, steps: ";
            close += "}}]";
        }
        return "procedure: n\nsteps: " + open + "[" + inner + "]" + close + "\n";
    };
    dir_.write("n16.yaml", nest("{run: [{move_to: {angle: 30 deg, rate: 60 deg/s}}, "
                                "{sample: {item: E, point: 30 deg}}]}"));
    for (int i = 15; i >= 0; --i) {
        dir_.write("n" + std::to_string(i) + ".yaml",
                   nest("{include: n" + std::to_string(i + 1) + ".yaml}"));
    }
    const CompileResult r = compile_procedure(file("n0.yaml"), StationLimits{});
    EXPECT_TRUE(r.ok()) << all(r);
    EXPECT_EQ(r.plan.files.size(), 17U);
    EXPECT_EQ(r.plan.readings, 1U);
}

// The real campaign is far inside every limit (the margins limits.hpp states).
TEST(LimitsMargin, TheClause7CampaignIsFarWithinTheLimits) {
    const std::string dir = std::string{GYROCAL_SOURCE_DIR} + "/procedures/clause7/";
    const StationLimits sim =
        station::load_station(std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml").limits;
    const CompileResult r = compile_procedure(dir + "full.yaml", sim);
    ASSERT_TRUE(r.ok()) << r.errors.front().describe();
    EXPECT_LT(r.plan.ops.size() * 50, kMaxOperations);
    EXPECT_LT(estimate_duration(r.plan, sim) * 20, kMaxStationTimeS);
    // full.yaml and 26 includes: 7.3, 7.1, 7.5 and 10 × 7.4, 7.6 and 8 × 7.4, 7.7 and 3 × 7.4.
    EXPECT_EQ(r.plan.files.size(), 27U);
    EXPECT_LT(r.plan.files.size() * 20, kMaxIncludes);
}

}  // namespace
}  // namespace gyrocal::engine
