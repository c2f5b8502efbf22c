// A chain that cannot be cut (issue 30 item 1): a discarded row keeps its place in the session's
// chain, its tombstone a link of its own whose hash covers what was discarded and why, so a row
// deleted behind the journal's back is always named by verify, whatever tombstone a forger makes
// up for it. The canonical bytes and the hashes a forger (or this test) computes are worked out
// here from docs/daemon.md "The journal's chain", through SQLite directly, not by the journal's
// code.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "chain_fixtures.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/journal/journal.hpp"
#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::journal {
namespace {

using gyrocal::test::expect_ok;
using gyrocal::test::k_reading;
using gyrocal::test::open_ok;
using namespace chain_test;

std::string field(char tag, const std::string& bytes) {
    return tag + std::to_string(bytes.size()) + ":" + bytes;
}

// README: the table's name, then every column but chain_hash, in the table's order (each
// chained table's columns are in the chain's order), its name and its value as stored.
std::string readme_bytes(const std::filesystem::path& path, const std::string& table,
                         std::int64_t rowid) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    const std::string sql = "SELECT * FROM " + table + " WHERE rowid = " + std::to_string(rowid);
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    std::string out = field('T', table);
    EXPECT_EQ(sqlite3_step(s), SQLITE_ROW) << sql;
    for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const std::string name = sqlite3_column_name(s, c);
        if (name == "chain_hash") {
            continue;
        }
        out += field('T', name);
        const auto* p = static_cast<const char*>(sqlite3_column_blob(s, c));
        const auto n = static_cast<std::size_t>(sqlite3_column_bytes(s, c));
        switch (sqlite3_column_type(s, c)) {
            case SQLITE_INTEGER:
                out += field('I', std::to_string(sqlite3_column_int64(s, c)));
                break;
            case SQLITE_FLOAT: {
                std::array<char, 64> buf{};
                const auto end =
                    std::to_chars(buf.data(), buf.data() + buf.size(), sqlite3_column_double(s, c));
                out += field('R', std::string{buf.data(), end.ptr});
                break;
            }
            case SQLITE_TEXT:
                out += field(
                    'T', std::string{reinterpret_cast<const char*>(sqlite3_column_text(s, c)), n});
                break;
            case SQLITE_BLOB:
                out += field('B', p == nullptr ? std::string{} : std::string{p, n});
                break;
            default:
                out += field('N', "");
        }
    }
    sqlite3_finalize(s);
    sqlite3_close(db);
    return out;
}

std::string hex(const std::string& bytes) {
    std::string out;
    for (const char c : bytes) {
        std::array<char, 3> b{};
        std::snprintf(b.data(), b.size(), "%02x",
                      static_cast<unsigned>(static_cast<unsigned char>(c)));
        out += b.data();
    }
    return out;
}

std::int64_t query_int(const std::filesystem::path& path, const std::string& sql) {
    return std::stoll(query_text(path, sql));
}

// How a forger makes up the tombstone of a row they deleted.
enum class Forgery {
    at_its_place,  // the way: the row's own seq and hash, nothing computed
    unlinked,      // the row's seq, hash and bytes, but no link of its own
    at_the_head,   // a link after the head, the row's hash copied, the head moved to it
    computed,      // every byte and hash worked out from the README, the head moved
};

struct Target {
    std::string table;
    std::string where;  // which row of full_session
    std::int64_t seq;   // its link (full_session's comment)
};

// Deletes the row and writes its tombstone as `how` says; returns its rowid.
std::int64_t forge(const std::filesystem::path& path, const Target& t, Forgery how) {
    const std::string row = "FROM " + t.table + " WHERE session_id = 's1' AND " + t.where;
    const std::int64_t rowid = query_int(path, "SELECT rowid " + row);
    EXPECT_EQ(query_int(path, "SELECT chain_seq " + row), t.seq) << t.table;
    const std::string hash = query_text(path, "SELECT chain_hash " + row);
    const std::string bytes = readme_bytes(path, t.table, rowid);
    const std::int64_t head =
        query_int(path, "SELECT chain_head_seq FROM sessions WHERE id = 's1'");
    const std::string head_hash =
        query_text(path, "SELECT chain_head_hash FROM sessions WHERE id = 's1'");
    tamper(path, "DELETE " + row);
    const std::string own_seq = how == Forgery::at_its_place ? std::to_string(t.seq)
                                : how == Forgery::unlinked   ? "NULL"
                                                             : std::to_string(head + 1);
    const std::string own_hash = how == Forgery::unlinked ? "NULL" : "'" + hash + "'";
    const std::string kept = how == Forgery::at_its_place ? "NULL" : "X'" + hex(bytes) + "'";
    tamper(path,
           "INSERT INTO chain_discarded (session_id, table_name, row_id, discarded_seq, "
           "discarded_hash, discarded_bytes, reason, discarded_at, chain_seq, chain_hash) VALUES "
           "('s1', '" +
               t.table + "', " + std::to_string(rowid) + ", " + std::to_string(t.seq) + ", '" +
               hash + "', " + kept + ", 'redone on resume', '2024-01-01T00:10:00.000Z', " +
               own_seq + ", " + own_hash + ")");
    if (how == Forgery::at_the_head || how == Forgery::computed) {
        std::string link = hash;
        if (how == Forgery::computed) {
            const std::int64_t id = query_int(path, "SELECT MAX(id) FROM chain_discarded");
            link = sha256_hex(head_hash + readme_bytes(path, "chain_discarded", id));
            tamper(path, "UPDATE chain_discarded SET chain_hash = '" + link +
                             "' WHERE id = " + std::to_string(id));
        }
        tamper(path, "UPDATE sessions SET chain_head_seq = " + std::to_string(head + 1) +
                         ", chain_head_hash = '" + link + "' WHERE id = 's1'");
    }
    return rowid;
}

// full_session's links: 3 is reading 1 of r0, 5 r0's commit, 6 its flag, 7 the turntable's
// statistics, 13 the finish event, 14 the issued certificate, 15 its issue event (the head).
const std::vector<Target> kTargets{
    {"events", "kind = 'issue'", 15},          {"events", "kind = 'finish'", 13},
    {"readings", "reading_index = 1", 3},      {"runs", "run_key = 'r0'", 5},
    {"flags", "code = 'environment'", 6},      {"device_stats", "role = 'turntable'", 7},
    {"issued_certificates", "serial = 1", 14},
};

TEST(JournalTombstone, EveryChainedTableNamesARowDeletedBehindAMadeUpTombstone) {
    for (const auto how :
         {Forgery::at_its_place, Forgery::unlinked, Forgery::at_the_head, Forgery::computed}) {
        for (const auto& t : kTargets) {
            SCOPED_TRACE(t.table + " " + t.where + ", forgery " +
                         std::to_string(static_cast<int>(how)));
            test::TempDir dir;
            const auto path = dir.path() / "journal.db";
            auto j = open_ok(path);
            full_session(j);
            ASSERT_TRUE(verify_ok(j, "s1").ok());
            const std::int64_t rowid = forge(path, t, how);
            const auto r = verify_ok(j, "s1");
            ASSERT_FALSE(r.ok()) << r.describe();
            EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::removed) << r.describe();
            EXPECT_EQ(r.first_bad->table, t.table) << r.describe();
            EXPECT_EQ(r.first_bad->rowid, rowid) << r.describe();
            EXPECT_EQ(r.first_bad->chain_seq, t.seq) << r.describe();
            const std::string named = t.table + " row " + std::to_string(rowid) + " (chain " +
                                      std::to_string(t.seq) + "): removed: it was deleted, and ";
            EXPECT_EQ(r.describe().substr(0, named.size()), named) << r.describe();
        }
    }
}

// The fully computed forgery passes every hash; what names it is that the journal discards only
// the readings of a run not committed before the discard.
TEST(JournalTombstone, AComputedTombstoneIsRefusedForWhatTheJournalNeverDiscards) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    forge(path, {"readings", "reading_index = 1", 3}, Forgery::computed);
    EXPECT_NE(verify_ok(j, "s1").describe().find(
                  "its run 'r0' was committed (chain 5) before it was discarded"),
              std::string::npos)
        << verify_ok(j, "s1").describe();

    test::TempDir other;
    auto k = open_ok(other.path() / "journal.db");
    full_session(k);
    forge(other.path() / "journal.db", {"events", "kind = 'finish'", 13}, Forgery::computed);
    EXPECT_NE(verify_ok(k, "s1").describe().find("no events row is ever discarded"),
              std::string::npos)
        << verify_ok(k, "s1").describe();
}

// A discard by the journal: links 1 and 3 (r0's readings) keep their places, their tombstones
// are links 4 and 5, each hash worked out here from the README's encoding over the reading's
// bytes as they were linked and the reason.
TEST(JournalTombstone, ADiscardedReadingKeepsItsPlaceAndItsTombstoneIsALink) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.begin_run("s1", "r0", 0));
    expect_ok(j.commit_reading("s1", k_reading("r0", 0)));                       // 1
    ASSERT_TRUE(j.append_event("s1", EventKind::fault, "turntable lost").ok());  // 2
    expect_ok(j.commit_reading("s1", k_reading("r0", 1)));                       // 3
    const std::string genesis = query_text(path, "SELECT chain_genesis FROM sessions");
    const std::string bytes1 = readme_bytes(path, "readings", 1);
    const std::string hash1 = query_text(path, "SELECT chain_hash FROM readings WHERE id = 1");
    ASSERT_EQ(sha256_hex(genesis + bytes1), hash1);
    const std::string hash3 = query_text(path, "SELECT chain_hash FROM readings WHERE id = 2");

    ASSERT_EQ(j.discard_uncommitted_run("s1", "r0", "the turntable was lost").value(), 2U);
    EXPECT_EQ(query_text(path, "SELECT COUNT(*) FROM readings"), "0");
    const std::string at =
        query_text(path, "SELECT discarded_at FROM chain_discarded WHERE id = 1");
    const std::string tombstone =
        field('T', "chain_discarded") + field('T', "id") + field('I', "1") +
        field('T', "session_id") + field('T', "s1") + field('T', "table_name") +
        field('T', "readings") + field('T', "row_id") + field('I', "1") +
        field('T', "discarded_seq") + field('I', "1") + field('T', "discarded_hash") +
        field('T', hash1) + field('T', "discarded_bytes") + field('B', bytes1) +
        field('T', "reason") + field('T', "the turntable was lost") + field('T', "discarded_at") +
        field('T', at) + field('T', "chain_seq") + field('I', "4");
    const std::string link4 = sha256_hex(hash3 + tombstone);
    EXPECT_EQ(query_text(path, "SELECT chain_hash FROM chain_discarded WHERE id = 1"), link4);
    EXPECT_EQ(query_text(path, "SELECT chain_seq FROM chain_discarded WHERE id = 2"), "5");
    EXPECT_EQ(query_text(path, "SELECT chain_head_seq FROM sessions"), "5");

    ASSERT_TRUE(j.append_event("s1", EventKind::resume, "redo run r0").ok());  // 6
    expect_ok(j.begin_run("s1", "r0", 0));
    expect_ok(j.commit_reading("s1", k_reading("r0", 0)));  // 7
    expect_ok(j.commit_run("s1", "r0", 10.0));              // 8: after the discard, as it must
    const auto r = verify_ok(j, "s1");
    ASSERT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.rows, 8);
    EXPECT_EQ(r.discarded, 2);
    ASSERT_EQ(r.discards.size(), 2U);
    EXPECT_EQ(r.discards[0].table, "readings");
    EXPECT_EQ(r.discards[0].chain_seq, 1);
    EXPECT_EQ(r.discards[0].tombstone_seq, 4);
    EXPECT_EQ(r.discards[0].reason, "the turntable was lost");
    EXPECT_TRUE(r.discards[0].content_kept);
    EXPECT_EQ(r.describe(),
              "journal chain of session s1: 8 rows, intact; 2 discarded: readings row 1 (chain "
              "1), readings row 2 (chain 3); unsigned (no head is signed)");

    // Editing what the tombstone keeps, or its reason, is found.
    tamper(path, "UPDATE chain_discarded SET reason = 'operator request' WHERE id = 2");
    auto bad = verify_ok(j, "s1");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.describe(),
              "readings row 2 (chain 3): removed: it was deleted, and its tombstone "
              "(chain_discarded row 2, chain 5) is no link of the chain: its content no longer "
              "matches its hash");
    tamper(path,
           "UPDATE chain_discarded SET reason = 'the turntable was lost' WHERE id = 2; UPDATE "
           "chain_discarded SET discarded_bytes = CAST(REPLACE(CAST(discarded_bytes AS TEXT), "
           "'I4:1000', 'I4:1001') AS BLOB) WHERE id = 1");
    bad = verify_ok(j, "s1");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.describe(),
              "readings row 1 (chain 1): removed: it was deleted, and its tombstone "
              "(chain_discarded row 1, chain 4) does not hold what chain 1 linked");
}

TEST(JournalTombstone, DeletingATombstoneLeavesAGapAtItsPlace) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.begin_run("s1", "r0", 0));
    expect_ok(j.commit_reading("s1", k_reading("r0", 0)));                       // 1
    ASSERT_TRUE(j.append_event("s1", EventKind::fault, "turntable lost").ok());  // 2
    ASSERT_EQ(j.discard_uncommitted_run("s1", "r0").value(), 1U);                // 3
    ASSERT_TRUE(j.append_event("s1", EventKind::resume, "redo").ok());           // 4
    ASSERT_TRUE(verify_ok(j, "s1").ok());
    EXPECT_EQ(verify_ok(j, "s1").discards[0].reason,
              "run 'r0' of session 's1' was interrupted before its commit; it is redone whole");
    tamper(path, "DELETE FROM chain_discarded");
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::removed);
    EXPECT_EQ(r.first_bad->missing_seq, 1);
}

// tests/data/journal-v4.sql: a journal of schema 4 (gyrocal 0.3.0) whose run r0 was discarded
// after two readings (links 2 and 3, kept as seq and hash only), redone, then r1; 13 links, head
// 13. Opening it migrates to 5: the two old tombstones become links 14 and 15, and it verifies.
std::string read_file(const char* path) {
    std::string out;
    if (std::FILE* f = std::fopen(path, "rb")) {
        std::array<char, 4096> buf{};
        std::size_t n = 0;
        while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) {
            out.append(buf.data(), n);
        }
        std::fclose(f);
    }
    return out;
}

TEST(JournalTombstone, AJournalOfSchemaFourOpensAndVerifiesWithItsDiscardsNamed) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    const std::string v4 = read_file(GYROCAL_TEST_DATA_DIR "/journal-v4.sql");
    ASSERT_NE(v4.find("PRAGMA user_version = 4;"), std::string::npos);
    tamper(path, v4);
    // Read-only, a journal of 4 is refused with the way out named.
    const auto ro = Journal::open_read_only(path);
    ASSERT_FALSE(ro.ok());
    EXPECT_NE(ro.error().message.find("schema version 4 is older"), std::string::npos);

    auto j = open_ok(path);
    EXPECT_EQ(j.schema_version().value(), 7);
    const auto r = verify_ok(j, "v4");
    ASSERT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.rows, 15);
    ASSERT_EQ(r.discards.size(), 2U);
    EXPECT_EQ(r.discards[0].chain_seq, 2);
    EXPECT_EQ(r.discards[0].tombstone_seq, 14);
    EXPECT_EQ(r.discards[1].chain_seq, 3);
    EXPECT_EQ(r.discards[1].tombstone_seq, 15);
    EXPECT_FALSE(r.discards[0].content_kept);
    EXPECT_EQ(
        r.describe(),
        "journal chain of session v4: 15 rows, intact; 2 discarded: readings row 1 (chain "
        "2, content not kept), readings row 2 (chain 3, content not kept); unsigned (no head is "
        "signed)");
    EXPECT_EQ(query_text(path, "SELECT chain_head_seq FROM sessions WHERE id = 'v4'"), "15");
    EXPECT_EQ(j.readings("v4").value().size(), 3U);  // r0's two redone, r1's one
    // The migrated journal takes new rows on its chain, and an old tombstone cannot be edited.
    ASSERT_TRUE(j.append_event("v4", EventKind::reanalyse, "results recomputed").ok());
    EXPECT_EQ(verify_ok(j, "v4").rows, 16);
    tamper(path, "UPDATE chain_discarded SET discarded_seq = 5 WHERE discarded_seq = 2");
    const auto bad = verify_ok(j, "v4");
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.first_bad->problem, ChainReport::Problem::removed);
    EXPECT_EQ(bad.first_bad->missing_seq, 2);  // the place it left
}

// Schema 4's own forgery, made before the migration (an event deleted, its seq and hash written
// into chain_discarded): the migration links it like any old tombstone, and verify names it.
TEST(JournalTombstone, ASchemaFourForgeryIsNamedAfterTheMigration) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    tamper(path, read_file(GYROCAL_TEST_DATA_DIR "/journal-v4.sql"));
    const std::int64_t id = query_int(path, "SELECT id FROM events WHERE kind = 'fault'");
    const std::int64_t seq = query_int(path, "SELECT chain_seq FROM events WHERE kind = 'fault'");
    ASSERT_EQ(seq, 4);
    tamper(path,
           "INSERT INTO chain_discarded SELECT session_id, chain_seq, 'events', id, chain_hash, "
           "'2026-12-24T00:00:00.000Z' FROM events WHERE kind = 'fault'; DELETE FROM events "
           "WHERE kind = 'fault'");
    auto j = open_ok(path);
    const auto r = verify_ok(j, "v4");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.describe(), "events row " + std::to_string(id) +
                                " (chain 4): removed: it was deleted, and no events row is ever "
                                "discarded (only the readings of a run that was not committed "
                                "are)");
}

}  // namespace
}  // namespace gyrocal::journal
