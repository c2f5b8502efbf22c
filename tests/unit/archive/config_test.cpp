// archive.yaml (gyrocal-archive(8) "CONFIGURATION"; issue 26 item 1): every key read back, and
// every mistake at its file:line:column with its key.

#include "gyrocal/archive/config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::archive {
namespace {

constexpr const char* kFull = R"(database: "service=gyrocal"
poll_ms: 250
journals:
  - { path: /var/lib/gyrocald/journal.sqlite, station: bay-2 }
  - path: other/journal.sqlite
    station: bay_3.b
)";

// The diagnostics of a file that must be refused, one line each.
std::string errors_of(const std::string& text) {
    test::TempDir dir;
    const auto file = dir.write("archive.yaml", text);
    try {
        load_archive_config(file);
    } catch (const InputError& e) {
        std::string all;
        for (const auto& d : e.diagnostics()) {
            all += d.describe() + "\n";
        }
        return all;
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
}

TEST(ArchiveConfig, AFullFileReadsBackEveryKey) {
    test::TempDir dir;
    const auto file = dir.write("archive.yaml", kFull);
    const ArchiveConfig c = load_archive_config(file);
    EXPECT_EQ(c.source, file.string());
    EXPECT_EQ(c.database, "service=gyrocal");
    EXPECT_EQ(c.poll_ms, 250);
    ASSERT_EQ(c.journals.size(), 2U);
    EXPECT_EQ(c.journals[0].path, "/var/lib/gyrocald/journal.sqlite");
    EXPECT_EQ(c.journals[0].station, "bay-2");
    // A relative path resolves against the file's folder.
    EXPECT_EQ(c.journals[1].path, dir.path() / "other/journal.sqlite");
    EXPECT_EQ(c.journals[1].station, "bay_3.b");
}

TEST(ArchiveConfig, PollDefaultsToHalfASecond) {
    test::TempDir dir;
    const auto file =
        dir.write("archive.yaml", "database: service=gyrocal\njournals: [{path: j, station: s}]\n");
    EXPECT_EQ(load_archive_config(file).poll_ms, 500);
}

TEST(ArchiveConfig, MistakesAreNamedAtTheirLineAndColumn) {
    // Line 2 column 10 is poll_ms's value; line 4 column 5 the second entry's mapping.
    const std::string e = errors_of(
        "database: service=gyrocal\npoll_ms: 5000\njournals:\n  - {path: a, station: bay 2}\n"
        "  - {path: a, station: s, colour: red}\n");
    EXPECT_NE(e.find("archive.yaml:2:10: poll_ms:"), std::string::npos) << e;
    EXPECT_NE(e.find("journals[0].station"), std::string::npos) << e;
    EXPECT_NE(e.find("no station identity"), std::string::npos) << e;
    EXPECT_NE(e.find("listed twice"), std::string::npos) << e;
    EXPECT_NE(e.find("colour"), std::string::npos) << e;
}

TEST(ArchiveConfig, RequiredKeysAreNamed) {
    const std::string e = errors_of("poll_ms: 100\n");
    EXPECT_NE(e.find("'database' is required"), std::string::npos) << e;
    EXPECT_NE(e.find("'journals' is required"), std::string::npos) << e;
    const std::string j = errors_of("database: x\njournals: [{path: a}]\n");
    EXPECT_NE(j.find("'station' is required"), std::string::npos) << j;
}

TEST(ArchiveConfig, APasswordInTheFileIsRefused) {
    for (const char* db :
         {"host=db user=archiver password=secret", "postgresql://archiver:secret@db.lab/gyrocal",
          "postgresql:///gyrocal?host=/run&password=x"}) {
        EXPECT_TRUE(names_password(db)) << db;
        const std::string e =
            errors_of(std::string{"database: \""} + db + "\"\njournals: [{path: a, station: s}]\n");
        EXPECT_NE(e.find("archive.yaml:1:11: database:"), std::string::npos) << e;
        EXPECT_NE(e.find("PGPASSFILE"), std::string::npos) << e;
    }
    for (const char* db : {"service=gyrocal", "postgresql://archiver@db.lab:5432/gyrocal",
                           "postgresql:///gyrocal?host=/run/postgresql&port=5433"}) {
        EXPECT_FALSE(names_password(db)) << db;
    }
}

}  // namespace
}  // namespace gyrocal::archive
