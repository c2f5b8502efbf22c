// The compiler's sources (issue 30 item 10): every file a compile read, once each, with the
// text it read, and the same compile from those texts alone, never from the disk. The expected
// texts are the fixtures' own, written here.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "gyrocal/engine/compiler.hpp"
#include "temp_file.hpp"

namespace gyrocal::engine {
namespace {

using ::testing::HasSubstr;
using test::TempDir;

constexpr const char* kTop = R"(procedure: top
spec_clause: "7.1"
requires: { axis: up }
steps:
  - include: parts/k.yaml
  - include: parts/k.yaml
analysis:
  items: [K]
)";
constexpr const char* kPart = R"(procedure: k
spec_clause: "7.1"
steps:
  - for_each:
      var: stop
      values: [60 deg, 120 deg]
      run:
        - move_to: { angle: 0 deg, rate: 60 deg/s }
        - zero: [turntable, gyro]
        - move_to: { angle: $stop, rate: 60 deg/s }
        - sample: { item: K, point: $stop }
)";

TEST(CompileSources, EveryFileReadOnceWithItsText) {
    TempDir dir;
    const auto top = dir.write("top.yaml", kTop);
    std::filesystem::create_directories(dir.path() / "parts");
    dir.write("parts/k.yaml", kPart);
    const CompileResult r = compile_procedure(top, StationLimits{});
    ASSERT_TRUE(r.ok()) << r.errors.front().describe();
    // Included twice: compiled twice (plan.files), read once.
    ASSERT_EQ(r.plan.files.size(), 3u);
    ASSERT_EQ(r.sources.size(), 2u);
    EXPECT_EQ(r.sources[0].first, top.string());
    EXPECT_EQ(r.sources[0].second, kTop);
    EXPECT_EQ(r.sources[1].first, r.plan.files[1]);
    EXPECT_EQ(r.sources[1].second, kPart);
}

TEST(CompileSources, TheSameCompileFromTheTextsWithoutTheFiles) {
    TempDir dir;
    const auto top = dir.write("top.yaml", kTop);
    std::filesystem::create_directories(dir.path() / "parts");
    dir.write("parts/k.yaml", kPart);
    const CompileResult from_disk = compile_procedure(top, StationLimits{});
    ASSERT_TRUE(from_disk.ok());
    std::map<std::string, std::string> texts(from_disk.sources.begin(), from_disk.sources.end());
    std::filesystem::remove_all(dir.path() / "parts");
    std::filesystem::remove(top);
    std::size_t asked = 0;
    const SourceReader read = [&](const std::string& path) -> std::optional<std::string> {
        ++asked;
        const auto it = texts.find(path);
        return it == texts.end() ? std::nullopt : std::optional<std::string>{it->second};
    };
    const CompileResult again = compile_procedure(top, StationLimits{}, read);
    ASSERT_TRUE(again.ok()) << again.errors.front().describe();
    EXPECT_EQ(asked, 2u);
    EXPECT_EQ(again.plan.files, from_disk.plan.files);
    EXPECT_EQ(again.plan.readings, 4u);  // 2 stops, included twice
    ASSERT_EQ(again.plan.runs.size(), from_disk.plan.runs.size());
    for (std::size_t i = 0; i < again.plan.runs.size(); ++i) {
        EXPECT_EQ(again.plan.runs[i].key, from_disk.plan.runs[i].key);
    }
    EXPECT_EQ(again.sources, from_disk.sources);
}

TEST(CompileSources, AFileTheReaderLacksIsNamed) {
    TempDir dir;
    const auto top = dir.write("top.yaml", kTop);
    const SourceReader read = [&](const std::string& path) -> std::optional<std::string> {
        if (path == top.string()) {
            return std::string{kTop};
        }
        return std::nullopt;
    };
    const CompileResult r = compile_procedure(top, StationLimits{}, read);
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.errors.front().message, HasSubstr("parts/k.yaml"));
    EXPECT_THAT(r.errors.front().message, HasSubstr("not in the snapshot"));
}

}  // namespace
}  // namespace gyrocal::engine
