// The embedded migrations (docs/archive.md "Schema"): one per archive/migrations/NNN_name.sql, by
// version, numbered 1, 2, 3… without a gap, each the file's bytes.

#include "gyrocal/archive/migrations.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "gyrocal/api/file_io.hpp"

namespace gyrocal::archive {
namespace {

TEST(ArchiveMigrations, EachFileIsEmbeddedInItsNumbersOrder) {
    // The reference: the folder itself, read here.
    std::map<int, std::pair<std::string, std::string>> files;
    for (const auto& e : std::filesystem::directory_iterator(
             std::filesystem::path{GYROCAL_SOURCE_DIR} / "archive" / "migrations")) {
        if (e.path().extension() != ".sql") {
            continue;
        }
        const std::string stem = e.path().stem().string();
        files[std::stoi(stem.substr(0, stem.find('_')))] = {
            stem, read_text_file(e.path().string(), std::size_t{1} << 20, "a migration")};
    }
    ASSERT_FALSE(files.empty());
    const auto embedded = migrations();
    ASSERT_EQ(embedded.size(), files.size());
    int expected = 1;
    for (const auto& m : embedded) {
        EXPECT_EQ(m.version, expected) << "a gap or a disorder before " << m.name;
        const auto& [name, sql] = files.at(m.version);
        EXPECT_EQ(m.name, name);
        EXPECT_EQ(m.sql, sql);
        ++expected;
    }
    EXPECT_EQ(latest_migration(), static_cast<int>(files.size()));
}

}  // namespace
}  // namespace gyrocal::archive
