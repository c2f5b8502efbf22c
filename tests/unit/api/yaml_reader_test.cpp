// The limits every YAML file of the project is read within (station, simulator, protocol and
// procedure files; issue 14): a bounded read of regular files only, a nesting depth and an
// alias-expanded node count, each refused at file:line:column. Expected positions are worked
// out by hand in the comments.

#include "gyrocal/api/yaml_reader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <string>

#include "temp_file.hpp"

namespace gyrocal {
namespace {

using ::testing::HasSubstr;

std::string repeated(const std::string& s, std::size_t n) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
        out += s;
    }
    return out;
}

// The one diagnostic of the InputError `f` throws.
template <typename F>
Diagnostic refusal(F&& f) {
    try {
        f();
    } catch (const InputError& e) {
        EXPECT_EQ(e.diagnostics().size(), 1U) << e.what();
        return e.diagnostics().front();
    }
    ADD_FAILURE() << "no InputError";
    return {};
}

TEST(YamlLimits, DeepNestingInAStationFile) {
    test::TempDir dir;
    // "sim: " then 10,000 "{a: ": the root mapping is level 1, the first '{' (column 6) level
    // 2, so the 64th '{' is level 65, at 6 + 63 × 4 = 258.
    const auto path = dir.write(
        "station.yaml", "station: s\nsim: " + repeated("{a: ", 10000) + "1" + repeated("}", 10000));
    const Diagnostic d = refusal([&] { load_yaml_file(path.string()); });
    EXPECT_EQ(d.describe(),
              path.string() + ":2:258: YAML nesting deeper than the limit of 64 levels");

    // 64 levels are read: the root and 63 sequences.
    const YAML::Node ok = parse_yaml("a: " + repeated("[", 63) + repeated("]", 63), "ok.yaml");
    EXPECT_TRUE(ok["a"].IsSequence());
}

TEST(YamlLimits, AliasBomb) {
    // x0 a scalar, x_k a sequence of 10 × x_(k−1): expanded sizes 1, 11, 111, 1111, 11111,
    // 111111. Through line 5 (x4): root 1 + (1 + 1) + (1 + 11) + (1 + 111) + (1 + 1111) + (1 +
    // 11111) = 12351; line 6 adds its key and sequence (12353) and 11111 per *x4: the eighth
    // reaches 12353 + 8 × 11111 = 101241 > 100000.
    std::string text = "x0: &x0 1\n";
    for (int k = 1; k <= 9; ++k) {
        const std::string prev = "*x" + std::to_string(k - 1);
        text += "x" + std::to_string(k) + ": &x" + std::to_string(k) + " [" + prev;
        for (int i = 1; i < 10; ++i) {
            text += ", " + prev;
        }
        text += "]\n";
    }
    const Diagnostic d = refusal([&] { parse_yaml(text, "bomb.yaml"); });
    // Line 6 "x5: &x5 [*x4, *x4, …": the k-th *x4 at column 10 + 5(k − 1), the eighth at 45.
    EXPECT_EQ(d.where.line, 6);
    EXPECT_EQ(d.where.column, 45);
    EXPECT_THAT(d.message, HasSubstr("the alias *x4 (11111 nodes) expands the document to more "
                                     "than the limit of 100000 YAML nodes"));

    // Aliases within the budget are read as before.
    EXPECT_EQ(parse_yaml("a: &a [1, 2]\nb: *a\n", "ok.yaml")["b"][1].as<int>(), 2);
}

TEST(YamlLimits, TooManyNodesWithoutAliases) {
    // 100,000 list items and the list and the root mapping and its key: 100,003 nodes, in
    // 300 KB (within the size limit). The list item that is node 100,001 is item 99,998, at
    // column 5 + 3 × 99997 = 299996.
    const std::string text = "a: [" + repeated("1, ", 99999) + "1]";
    const Diagnostic d = refusal([&] { parse_yaml(text, "many.yaml"); });
    EXPECT_EQ(d.where.line, 1);
    EXPECT_EQ(d.where.column, 299996);
    EXPECT_EQ(d.message, "the document has more than the limit of 100000 YAML nodes");
}

TEST(YamlLimits, OnlyRegularFilesAreRead) {
    test::TempDir dir;
    const std::string fifo = (dir.path() / "fifo.yaml").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Opened without blocking (a FIFO with no writer would wait forever), then refused.
    EXPECT_EQ(refusal([&] { load_yaml_file(fifo); }).describe(),
              fifo + ": not a regular file (a FIFO)");
    EXPECT_EQ(refusal([&] { load_yaml_file("/dev/zero"); }).describe(),
              "/dev/zero: not a regular file (a character device)");
    EXPECT_EQ(refusal([&] { load_yaml_file(dir.path().string()); }).describe(),
              dir.path().string() + ": not a regular file (a directory)");
    EXPECT_THAT(refusal([&] { load_yaml_file((dir.path() / "none.yaml").string()); }).message,
                HasSubstr("cannot open: No such file or directory"));
}

TEST(YamlLimits, FilesBeyondTheSizeLimit) {
    test::TempDir dir;
    // A file of exactly the limit is read: a comment of 1 MiB − 1 bytes and its newline.
    const std::string full = "#" + std::string(kMaxYamlFileBytes - 2, 'x') + "\n";
    EXPECT_EQ(read_yaml_text(dir.write("full.yaml", full).string()).size(), kMaxYamlFileBytes);
    // One more byte is refused, at that byte: line 2, column 1.
    const auto over = dir.write("over.yaml", full + "a");
    EXPECT_EQ(refusal([&] { load_yaml_file(over.string()); }).describe(),
              over.string() +
                  ":2:1: the file is 1048577 bytes, more than the limit of 1048576 bytes (1 MiB) "
                  "for a YAML file");
    // Text given to the parser directly is held to the same limit.
    EXPECT_EQ(refusal([&] { parse_yaml(full + "a", "text.yaml"); }).where.line, 2);
}

}  // namespace
}  // namespace gyrocal
