#include "gyrocal/journal/journal.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::journal {
namespace {

using analysis::Item;
using gyrocal::test::expect_ok;
using gyrocal::test::k_reading;
using gyrocal::test::make_session;
using gyrocal::test::open_ok;

std::vector<std::int64_t> indices(const std::vector<JournalReading>& rs) {
    std::vector<std::int64_t> out;
    for (const auto& r : rs) {
        out.push_back(r.reading_index);
    }
    return out;
}

TEST(JournalOpen, CreatesTheSchemaOnFirstOpenInWalWithFullSync) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_EQ(j.schema_version().value(), kSchemaVersion);
    EXPECT_EQ(j.schema_version().value(), 7);
    EXPECT_EQ(j.journal_mode().value(), "wal");
    EXPECT_EQ(j.synchronous().value(), 2);  // FULL

    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db,
                                 "SELECT name FROM sqlite_master WHERE type = 'table' "
                                 "ORDER BY name",
                                 -1, &s, nullptr),
              SQLITE_OK);
    std::vector<std::string> tables;
    while (sqlite3_step(s) == SQLITE_ROW) {
        tables.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(s, 0)));
    }
    sqlite3_finalize(s);
    sqlite3_close(db);
    EXPECT_EQ(tables,
              (std::vector<std::string>{
                  "certificates", "chain_discarded", "chain_heads", "device_stats", "events",
                  "flags", "issued_certificates", "journal_identity", "procedure_files", "readings",
                  "results", "runs", "sessions", "static_chunks", "station_keys"}));
}

// Issue 30 item 10: the procedure's files as the compile read them, in order, with their
// hashes, beside the session's row; none for a session created without them.
TEST(JournalProcedureFiles, StoredWithTheSessionInOrder) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    SessionRecord r = make_session("s1");
    r.procedure_files = {{"top.yaml", std::string(64, 'c'), "procedure: top\n"},
                         {"parts/k.yaml", std::string(64, 'd'), "procedure: k\n"}};
    expect_ok(j.create_session(r));
    expect_ok(j.create_session(make_session("s2")));
    const auto files = j.procedure_files("s1");
    ASSERT_TRUE(files.ok());
    ASSERT_EQ(files.value().size(), 2u);
    EXPECT_EQ(files.value()[0].name, "top.yaml");
    EXPECT_EQ(files.value()[0].sha256, std::string(64, 'c'));
    EXPECT_EQ(files.value()[0].text, "procedure: top\n");
    EXPECT_EQ(files.value()[1].name, "parts/k.yaml");
    EXPECT_EQ(files.value()[1].text, "procedure: k\n");
    EXPECT_TRUE(j.procedure_files("s2").value().empty());
    EXPECT_FALSE(j.verify("s1").value().first_bad.has_value());  // the chain as before
}

// Issue 30 item 9: a UUID drawn once, the same on every later open, another for another file.
TEST(JournalIdentity, DrawnOnceAndKept) {
    test::TempDir dir;
    std::string first;
    {
        auto j = open_ok(dir.path() / "a.db");
        first = j.identity().value();
    }
    ASSERT_EQ(first.size(), 36u);
    EXPECT_EQ(first[14], '4');  // version 4
    EXPECT_EQ(open_ok(dir.path() / "a.db").identity().value(), first);
    EXPECT_NE(open_ok(dir.path() / "b.db").identity().value(), first);
}

// A journal of release 0.1 (schema 1, tests/data/journal-v1.sql) with a session, a committed
// run and a reading: opening it migrates to 5 (through 2, 3 and 4) in place, keeps the data (the
// new columns are null for old rows), and the new features work on it.
TEST(JournalOpen, MigratesAVersionOneJournalKeepingItsData) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    std::string v1;
    if (std::FILE* f = std::fopen(GYROCAL_TEST_DATA_DIR "/journal-v1.sql", "rb")) {
        char buf[4096];
        std::size_t n = 0;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
            v1.append(buf, n);
        }
        std::fclose(f);
    }
    ASSERT_NE(v1.find("PRAGMA user_version = 1"), std::string::npos);
    {
        sqlite3* db = nullptr;
        ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
        const std::string rows =
            "INSERT INTO sessions VALUES ('old', 'running', 's.yaml', 'h', 'snap', 'p.yaml', "
            "'h', 'snap', 'M', 'SN', 'op', 0, '2026-01-01T00:00:00Z', '2026-01-01T00:00:00Z', "
            "'', '');"
            "INSERT INTO runs VALUES ('old', 'r0', 0, 'committed', 't', 't');"
            "INSERT INTO readings (session_id, run_key, reading_index, trigger_id, host_time, "
            "item, t_s, gyro_deg) VALUES ('old', 'r0', 0, 7, 't', 'Bs', 1.5, 0.25);";
        ASSERT_EQ(sqlite3_exec(db, (v1 + rows).c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
            << sqlite3_errmsg(db);
        sqlite3_close(db);
    }
    auto j = open_ok(path);
    EXPECT_EQ(j.schema_version().value(), 7);
    const auto readings = j.readings("old");
    ASSERT_TRUE(readings.ok()) << readings.error().describe();
    ASSERT_EQ(readings.value().size(), 1U);
    EXPECT_EQ(readings.value()[0].trigger_id, 7U);
    EXPECT_EQ(readings.value()[0].reading.gyro_deg, 0.25);
    EXPECT_FALSE(readings.value()[0].temperature_c.has_value());
    const auto runs = j.committed_runs("old");
    ASSERT_TRUE(runs.ok());
    ASSERT_EQ(runs.value().size(), 1U);
    EXPECT_FALSE(runs.value()[0].end_station_time_s.has_value());
    expect_ok(j.append_flag("old", {"environment", "checked after the migration"}));
    ASSERT_EQ(j.flags("old").value().size(), 1U);
    EXPECT_TRUE(j.device_stats("old").value().empty());  // no statistics for old runs
}

// Each committed run's device statistics (issue 10) are stored with the run, in the same
// transaction, and read back as stored, per device, in order; a discarded run has none.
TEST(JournalDeviceStats, AreStoredWithTheirRunAndReadBackInOrder) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.begin_run("s1", "r0", 0));
    drivers::DeviceStats table;
    table.requests = 120;
    table.retries = 2;
    table.timeouts = 1;
    table.reconnects = 1;
    table.last_error = "turntable: no reply to POS? within 500 ms";
    drivers::DeviceStats gyro;
    gyro.requests = 40;
    gyro.frames_lost = 3;
    gyro.frames_duplicate = 1;
    gyro.frames_late = 4;
    gyro.garbage = 17;
    gyro.bad_checksums = 5;
    gyro.errors = 6;
    const std::vector<RunDeviceStats> stats{{"r0", "turntable", "bay2 table", table},
                                            {"r0", "gyro", "bay2 gyro", gyro}};
    expect_ok(j.commit_run("s1", "r0", 12.5, {}, stats));
    expect_ok(j.begin_run("s1", "r1", 1));
    ASSERT_TRUE(j.discard_uncommitted_run("s1", "r1").ok());

    const auto back = j.device_stats("s1");
    ASSERT_TRUE(back.ok()) << back.error().describe();
    ASSERT_EQ(back.value().size(), 2U);
    const auto& t = back.value()[0];
    EXPECT_EQ(t.run_key, "r0");
    EXPECT_EQ(t.role, "turntable");
    EXPECT_EQ(t.device, "bay2 table");
    EXPECT_EQ(t.stats.requests, 120U);
    EXPECT_EQ(t.stats.retries, 2U);
    EXPECT_EQ(t.stats.timeouts, 1U);
    EXPECT_EQ(t.stats.reconnects, 1U);
    EXPECT_EQ(t.stats.last_error, "turntable: no reply to POS? within 500 ms");
    const auto& g = back.value()[1];
    EXPECT_EQ(g.role, "gyro");
    EXPECT_EQ(g.stats.frames_lost, 3U);
    EXPECT_EQ(g.stats.frames_duplicate, 1U);
    EXPECT_EQ(g.stats.frames_late, 4U);
    EXPECT_EQ(g.stats.garbage, 17U);
    EXPECT_EQ(g.stats.bad_checksums, 5U);
    EXPECT_EQ(g.stats.errors, 6U);
    EXPECT_EQ(g.stats.last_error, "");
    EXPECT_TRUE(j.device_stats("other").value().empty());
}

TEST(JournalOpen, ReopeningKeepsTheSchemaAndTheData) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("s1")));
    }
    auto j = open_ok(path);
    EXPECT_EQ(j.schema_version().value(), 7);
    EXPECT_EQ(j.journal_mode().value(), "wal");
    EXPECT_EQ(j.synchronous().value(), 2);
    const auto s = j.session("s1");
    ASSERT_TRUE(s.ok());
    EXPECT_EQ(s.value().instrument_serial, "SN42");
    EXPECT_EQ(s.value().operator_name, "ada");
    EXPECT_TRUE(s.value().unattended);
    EXPECT_EQ(s.value().state, SessionState::running);
    EXPECT_EQ(s.value().station_snapshot, "station: sim\n");
}

TEST(JournalOpen, RefusesASchemaNewerThanThisProgram) {
    test::TempDir dir;
    const auto path = dir.path() / "future.db";
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA user_version = 99", nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);

    const auto j = Journal::open(path);
    ASSERT_FALSE(j.ok());
    EXPECT_EQ(j.error().code, Errc::not_supported);
    const std::string m = j.error().message;
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
    EXPECT_NE(m.find("schema version 99 is newer than this program's (7)"), std::string::npos) << m;
}

TEST(JournalOpen, ACorruptFileIsAnErrorNamingIt) {
    test::TempDir dir;
    const auto path = dir.path() / "corrupt.db";
    dir.write("corrupt.db", std::string(4096, 'x'));
    const auto j = Journal::open(path);
    ASSERT_FALSE(j.ok());
    EXPECT_EQ(j.error().code, Errc::io);
    EXPECT_NE(j.error().message.find(path.string()), std::string::npos) << j.error().message;
    EXPECT_NE(j.error().message.find("not a database"), std::string::npos) << j.error().message;
}

TEST(JournalOpen, AnUnopenablePathIsAnErrorNamingIt) {
    test::TempDir dir;
    const auto path = dir.path() / "no-such-dir" / "journal.db";
    const auto j = Journal::open(path);
    ASSERT_FALSE(j.ok());
    EXPECT_EQ(j.error().code, Errc::io);
    EXPECT_NE(j.error().message.find(path.string()), std::string::npos) << j.error().message;
    EXPECT_NE(j.error().message.find("cannot open"), std::string::npos) << j.error().message;
}

TEST(JournalReadings, ACommittedReadingIsThereAfterReopening) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("s1")));
        expect_ok(j.begin_run("s1", "7.4/rate=60/pointing=up/repeat=1", 0));
        JournalReading e;
        e.run_key = "7.4/rate=60/pointing=up/repeat=1";
        e.reading_index = 0;
        e.trigger_id = 4000000000U;
        e.station_time_s = 12.25;
        e.host_time = "2024-05-01T12:00:00.000Z";
        e.reading.item = Item::E;
        e.reading.repeat = 1;
        e.reading.rate_deg_s = 60.0;
        e.reading.pointing = Pointing::north;
        e.reading.point_deg = 90.0;
        e.reading.t_s = 3.5;
        e.reading.table_deg = 90.0001;
        e.reading.gyro_deg = 89.99995;
        expect_ok(j.commit_reading("s1", e));
        expect_ok(j.commit_reading("s1", k_reading("7.4/rate=60/pointing=up/repeat=1", 1)));
    }
    auto j = open_ok(path);
    const auto rs = j.readings("s1");
    ASSERT_TRUE(rs.ok());
    ASSERT_EQ(rs.value().size(), 2U);
    const auto& e = rs.value()[0];
    EXPECT_EQ(e.run_key, "7.4/rate=60/pointing=up/repeat=1");
    EXPECT_EQ(e.reading_index, 0);
    EXPECT_EQ(e.trigger_id, 4000000000U);
    EXPECT_EQ(e.station_time_s, 12.25);
    EXPECT_EQ(e.host_time, "2024-05-01T12:00:00.000Z");
    EXPECT_EQ(e.reading.item, Item::E);
    EXPECT_EQ(e.reading.repeat, 1);
    EXPECT_EQ(e.reading.rate_deg_s, 60.0);
    EXPECT_EQ(e.reading.pointing, Pointing::north);
    EXPECT_EQ(e.reading.point_deg, 90.0);
    EXPECT_EQ(e.reading.t_s, 3.5);
    EXPECT_EQ(e.reading.table_deg, 90.0001);
    EXPECT_EQ(e.reading.gyro_deg, 89.99995);
    EXPECT_FALSE(e.reading.gyro_counts.has_value());

    const auto& k = rs.value()[1];
    EXPECT_EQ(k.reading.item, Item::K);
    EXPECT_EQ(k.trigger_id, 101U);
    EXPECT_EQ(k.station_time_s, 10.0);
    EXPECT_EQ(k.reading.gyro_counts, 1001);
    EXPECT_EQ(k.reading.point_deg, 360.0);
    EXPECT_FALSE(k.reading.repeat.has_value());
    EXPECT_FALSE(k.reading.pointing.has_value());
    EXPECT_FALSE(k.reading.gyro_deg.has_value());
    EXPECT_FALSE(k.host_time.empty());  // filled in by commit_reading
}

// The child journals run r0 (readings 0, 1, 2, committed) and begins r1 (readings 3, 4), then
// dies in `how`, without closing the journal. Every reading whose commit returned must be there.
enum class Death { sigkill, exit };

void journal_then_die(const std::filesystem::path& path, Death how) {
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        ::close(ready[0]);
        auto opened = Journal::open(path);
        if (!opened) {
            ::_exit(10);
        }
        auto& j = opened.value();
        bool ok = j.create_session(make_session("s1")).ok() && j.begin_run("s1", "r0", 0).ok();
        for (std::int64_t i = 0; i < 3; ++i) {
            ok = ok && j.commit_reading("s1", k_reading("r0", i)).ok();
        }
        ok = ok && j.commit_run("s1", "r0").ok() && j.begin_run("s1", "r1", 1).ok();
        for (std::int64_t i = 3; i < 5; ++i) {
            ok = ok && j.commit_reading("s1", k_reading("r1", i)).ok();
        }
        if (!ok) {
            ::_exit(11);
        }
        if (how == Death::exit) {
            ::_exit(0);  // no destructors: the connection is never closed
        }
        const char c = 'r';
        if (::write(ready[1], &c, 1) != 1) {
            ::_exit(12);
        }
        for (;;) {
            ::pause();
        }
    }
    ::close(ready[1]);
    if (how == Death::sigkill) {
        char c = 0;
        ASSERT_EQ(::read(ready[0], &c, 1), 1);  // the child has committed reading 4
        ASSERT_EQ(::kill(child, SIGKILL), 0);
    }
    ::close(ready[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    if (how == Death::sigkill) {
        ASSERT_TRUE(WIFSIGNALED(status));
        EXPECT_EQ(WTERMSIG(status), SIGKILL);
    } else {
        ASSERT_TRUE(WIFEXITED(status));
        ASSERT_EQ(WEXITSTATUS(status), 0);
    }
}

void expect_resumable_after_death(Death how) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    journal_then_die(path, how);

    auto j = open_ok(path);
    // Exactly the five committed readings, r0 committed and r1 started.
    EXPECT_EQ(indices(j.readings("s1").value()), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    EXPECT_EQ(j.committed_run_keys("s1").value(), (std::set<std::string>{"r0"}));
    EXPECT_EQ(j.uncommitted_run_keys("s1").value(), (std::vector<std::string>{"r1"}));
    const std::vector<std::string> plan{"r0", "r1", "r2"};
    EXPECT_EQ(j.first_unfinished_run_index("s1", plan).value(), std::optional<std::size_t>{1});
    ASSERT_EQ(j.unfinished_sessions().value().size(), 1U);

    // Resume: discard r1's two readings, redo r1 with the same reading indices.
    EXPECT_EQ(j.discard_uncommitted_run("s1", "r1").value(), 2U);
    EXPECT_EQ(indices(j.readings("s1").value()), (std::vector<std::int64_t>{0, 1, 2}));
    expect_ok(j.begin_run("s1", "r1", 1));
    expect_ok(j.commit_reading("s1", k_reading("r1", 3)));
    expect_ok(j.commit_reading("s1", k_reading("r1", 4)));
    expect_ok(j.commit_run("s1", "r1"));
    EXPECT_EQ(j.first_unfinished_run_index("s1", plan).value(), std::optional<std::size_t>{2});
    const auto rs = j.readings("s1").value();
    EXPECT_EQ(indices(rs), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    EXPECT_EQ(rs[4].reading.gyro_counts, 1004);
}

TEST(JournalCrash, ReadingsCommittedBeforeASigkillAreAllThereOnce) {
    expect_resumable_after_death(Death::sigkill);
}

TEST(JournalCrash, ReadingsCommittedBeforeAnExitWithoutCloseAreAllThereOnce) {
    expect_resumable_after_death(Death::exit);
}

TEST(JournalRuns, DiscardRemovesOnlyThatRunsReadings) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("a")));
    expect_ok(j.create_session(make_session("b")));
    expect_ok(j.begin_run("a", "r0", 0));
    expect_ok(j.commit_reading("a", k_reading("r0", 0)));
    expect_ok(j.commit_reading("a", k_reading("r0", 1)));
    expect_ok(j.commit_run("a", "r0"));
    expect_ok(j.begin_run("a", "r1", 1));
    expect_ok(j.commit_reading("a", k_reading("r1", 2)));
    expect_ok(j.commit_reading("a", k_reading("r1", 3)));
    expect_ok(j.begin_run("b", "r1", 1));  // same key, other session
    expect_ok(j.commit_reading("b", k_reading("r1", 2)));

    EXPECT_EQ(j.discard_uncommitted_run("a", "r1").value(), 2U);
    EXPECT_EQ(indices(j.readings("a").value()), (std::vector<std::int64_t>{0, 1}));
    EXPECT_EQ(indices(j.readings("b").value()), (std::vector<std::int64_t>{2}));
    ASSERT_EQ(j.runs("a").value().size(), 1U);
    EXPECT_EQ(j.runs("a").value()[0].run_key, "r0");

    // A committed run is kept, and an unknown run deletes nothing.
    const auto committed = j.discard_uncommitted_run("a", "r0");
    ASSERT_FALSE(committed.ok());
    EXPECT_EQ(committed.error().code, Errc::invalid_state);
    EXPECT_NE(committed.error().message.find("run 'r0' of session 'a' is committed"),
              std::string::npos)
        << committed.error().message;
    EXPECT_EQ(j.discard_uncommitted_run("a", "r9").value(), 0U);
    EXPECT_EQ(indices(j.readings("a").value()), (std::vector<std::int64_t>{0, 1}));
}

TEST(JournalRuns, ADuplicateReadingIndexIsRefused) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("a")));
    expect_ok(j.create_session(make_session("b")));
    expect_ok(j.begin_run("a", "r0", 0));
    expect_ok(j.begin_run("a", "r1", 1));
    expect_ok(j.commit_reading("a", k_reading("r0", 7)));

    const auto again = j.commit_reading("a", k_reading("r0", 7));
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.error().code, Errc::invalid_state);
    EXPECT_NE(again.error().message.find("session 'a' already holds reading 7 (run 'r0')"),
              std::string::npos)
        << again.error().message;
    EXPECT_FALSE(j.commit_reading("a", k_reading("r1", 7)).ok());  // other run, same session

    expect_ok(j.begin_run("b", "r0", 0));
    expect_ok(j.commit_reading("b", k_reading("r0", 7)));  // other session: allowed
    EXPECT_EQ(j.readings("a").value().size(), 1U);
    EXPECT_EQ(j.readings("b").value().size(), 1U);
}

TEST(JournalRuns, RunLifecycleIsEnforced) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("a")));
    EXPECT_FALSE(j.begin_run("nobody", "r0", 0).ok());
    const auto not_begun = j.commit_reading("a", k_reading("r0", 0));
    ASSERT_FALSE(not_begun.ok());
    EXPECT_NE(not_begun.error().message.find("run 'r0' of session 'a' was not begun"),
              std::string::npos);
    EXPECT_FALSE(j.commit_run("a", "r0").ok());

    expect_ok(j.begin_run("a", "r0", 0));
    EXPECT_FALSE(j.begin_run("a", "r0", 0).ok());  // already started
    expect_ok(j.commit_reading("a", k_reading("r0", 0)));
    expect_ok(j.commit_run("a", "r0"));
    EXPECT_FALSE(j.commit_run("a", "r0").ok());
    EXPECT_FALSE(j.commit_reading("a", k_reading("r0", 1)).ok());  // run closed
    EXPECT_FALSE(j.begin_run("a", "r0", 0).ok());

    const auto runs = j.committed_runs("a").value();
    ASSERT_EQ(runs.size(), 1U);
    EXPECT_EQ(runs[0].run_key, "r0");
    EXPECT_EQ(runs[0].state, RunState::committed);
    EXPECT_FALSE(runs[0].committed_at.empty());
}

TEST(JournalSessions, UnfinishedSessionsAndMarkBroken) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("s1", SessionState::running, "2024-01-01T00:00:01Z")));
    expect_ok(j.create_session(make_session("s2", SessionState::paused, "2024-01-01T00:00:02Z")));
    expect_ok(
        j.create_session(make_session("s3", SessionState::suspended, "2024-01-01T00:00:03Z")));
    expect_ok(j.create_session(make_session("s4", SessionState::finished, "2024-01-01T00:00:04Z")));
    expect_ok(j.create_session(make_session("s5", SessionState::created, "2024-01-01T00:00:05Z")));
    expect_ok(j.create_session(make_session("s6", SessionState::aborted, "2024-01-01T00:00:06Z")));
    EXPECT_FALSE(j.create_session(make_session("s1")).ok());  // id taken

    auto ids = [&] {
        std::vector<std::string> out;
        const auto sessions = j.unfinished_sessions().value();
        for (const auto& s : sessions) {
            out.push_back(s.id);
        }
        return out;
    };
    EXPECT_EQ(ids(), (std::vector<std::string>{"s1", "s2", "s3"}));

    expect_ok(j.mark_broken("s2", "procedure file changed since the session started"));
    EXPECT_EQ(ids(), (std::vector<std::string>{"s1", "s3"}));
    const auto s2 = j.session("s2").value();
    EXPECT_EQ(s2.state, SessionState::broken);
    EXPECT_EQ(s2.broken_reason, "procedure file changed since the session started");
    const auto ev = j.events("s2").value();
    ASSERT_EQ(ev.size(), 1U);
    EXPECT_EQ(ev[0].kind, EventKind::broken);
    EXPECT_EQ(ev[0].seq, 1);
    EXPECT_EQ(ev[0].reason, "procedure file changed since the session started");

    // Final states stay final.
    const auto revive = j.set_state("s2", SessionState::running, "retry");
    ASSERT_FALSE(revive.ok());
    EXPECT_NE(revive.error().message.find("session 's2' is broken; it cannot become running"),
              std::string::npos)
        << revive.error().message;
    EXPECT_FALSE(j.mark_broken("s4", "late").ok());
    EXPECT_FALSE(j.mark_broken("nobody", "x").ok());
    EXPECT_EQ(j.session("s4").value().state, SessionState::finished);

    expect_ok(j.set_state("s1", SessionState::finished, "all runs committed"));
    EXPECT_EQ(ids(), (std::vector<std::string>{"s3"}));
    EXPECT_EQ(j.session("s1").value().state_reason, "all runs committed");

    const auto all = j.list_sessions().value();
    ASSERT_EQ(all.size(), 6U);
    EXPECT_EQ(all[0].id, "s1");
    EXPECT_EQ(all[1].state, SessionState::broken);
    EXPECT_EQ(all[5].id, "s6");
}

TEST(JournalSessions, EventsAreNumberedPerSession) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("a")));
    expect_ok(j.create_session(make_session("b")));
    EXPECT_EQ(j.append_event("a", EventKind::start, "", 0.0).value().seq, 1);
    EXPECT_EQ(j.append_event("b", EventKind::start, "").value().seq, 1);
    EXPECT_EQ(j.append_event("a", EventKind::suspend, "temperature 21.3 °C", 120.5).value().seq, 2);
    EXPECT_EQ(j.append_event("a", EventKind::resume, "held for 600 s", 900.0).value().seq, 3);
    EXPECT_FALSE(j.append_event("nobody", EventKind::start, "").ok());

    const auto ev = j.events("a").value();
    ASSERT_EQ(ev.size(), 3U);
    EXPECT_EQ(ev[1].kind, EventKind::suspend);
    EXPECT_EQ(ev[1].reason, "temperature 21.3 °C");
    EXPECT_EQ(ev[1].station_time_s, 120.5);
    EXPECT_EQ(ev[2].kind, EventKind::resume);
    EXPECT_FALSE(ev[0].wall_time.empty());
    EXPECT_FALSE(j.events("b").value()[0].station_time_s.has_value());
}

TEST(JournalSessions, ResultsAndCertificateAreStoredAndReplaced) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    const std::vector<std::uint8_t> pdf{'%', 'P', 'D', 'F', 0x00, 0xFF, 0x0A};
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("a")));
        EXPECT_FALSE(j.results("a").value().has_value());
        EXPECT_FALSE(j.certificate("a").value().has_value());
        expect_ok(j.store_results("a", R"({"K": 1})"));
        expect_ok(j.store_results("a", R"({"K": 2})"));
        expect_ok(j.store_certificate("a", pdf));
        EXPECT_FALSE(j.store_results("nobody", "{}").ok());
        EXPECT_FALSE(j.store_certificate("nobody", pdf).ok());
    }
    auto j = open_ok(path);
    EXPECT_EQ(j.results("a").value(), std::optional<std::string>{R"({"K": 2})"});
    EXPECT_EQ(j.certificate("a").value(), std::optional<std::vector<std::uint8_t>>{pdf});
}

TEST(JournalResume, FirstUnfinishedRunIsTheFirstKeyNotCommitted) {
    const std::vector<std::string> plan{"a", "b", "c"};
    EXPECT_EQ(first_unfinished_run(plan, {}), std::optional<std::size_t>{0});
    EXPECT_EQ(first_unfinished_run(plan, {"a", "c"}), std::optional<std::size_t>{1});
    EXPECT_EQ(first_unfinished_run(plan, {"a", "b"}), std::optional<std::size_t>{2});
    EXPECT_EQ(first_unfinished_run(plan, {"a", "b", "c"}), std::nullopt);
    EXPECT_EQ(first_unfinished_run(plan, {"x"}), std::optional<std::size_t>{0});
}

// The flags as "code: message" lines, to compare in one go.
std::vector<std::string> flag_lines(const std::vector<analysis::Flag>& fs) {
    std::vector<std::string> out;
    for (const auto& f : fs) {
        out.push_back(f.code + ": " + f.message);
    }
    return out;
}

TEST(JournalRuns, CommitRunStoresTheEndStationTimeAndItsFlags) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("a")));
        expect_ok(j.begin_run("a", "r0", 0));
        expect_ok(j.commit_reading("a", k_reading("r0", 0)));
        const std::vector<analysis::Flag> flags{{"read_delay", "run r0 read 31 s late"},
                                                {"bs_readings", "only 11 Bs readings"}};
        expect_ok(j.commit_run("a", "r0", 1234.5, flags));
        expect_ok(j.begin_run("a", "r1", 1));
        expect_ok(j.commit_reading("a", k_reading("r1", 1)));
        expect_ok(j.commit_run("a", "r1"));  // no end time, no flags
        expect_ok(j.begin_run("a", "r2", 2));
    }
    auto j = open_ok(path);
    const auto runs = j.runs("a").value();
    ASSERT_EQ(runs.size(), 3U);
    EXPECT_EQ(runs[0].end_station_time_s, std::optional<double>{1234.5});
    EXPECT_FALSE(runs[1].end_station_time_s.has_value());
    EXPECT_EQ(runs[2].state, RunState::started);
    EXPECT_FALSE(runs[2].end_station_time_s.has_value());
    EXPECT_EQ(flag_lines(j.flags("a").value()),
              (std::vector<std::string>{"read_delay: run r0 read 31 s late",
                                        "bs_readings: only 11 Bs readings"}));
}

TEST(JournalFlags, ADiscardedOrRefusedRunsFlagsNeverAppear) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("a")));
    expect_ok(j.begin_run("a", "r0", 0));
    expect_ok(j.commit_reading("a", k_reading("r0", 0)));
    expect_ok(j.commit_run("a", "r0", 10.0, std::vector<analysis::Flag>{{"f0", "from r0"}}));

    // r1 is begun, takes a reading, and is discarded (a crash mid-run): it never reached
    // commit_run, so whatever it had found is not in the journal.
    expect_ok(j.begin_run("a", "r1", 1));
    expect_ok(j.commit_reading("a", k_reading("r1", 1)));
    EXPECT_EQ(j.discard_uncommitted_run("a", "r1").value(), 1U);
    EXPECT_EQ(flag_lines(j.flags("a").value()), (std::vector<std::string>{"f0: from r0"}));

    // A refused commit_run stores none of its flags: committing r0 again, or a run not begun.
    const std::vector<analysis::Flag> stray{{"stray", "must not be stored"}};
    EXPECT_FALSE(j.commit_run("a", "r0", 20.0, stray).ok());
    EXPECT_FALSE(j.commit_run("a", "r9", 20.0, stray).ok());
    EXPECT_EQ(j.runs("a").value()[0].end_station_time_s, std::optional<double>{10.0});

    // The redone r1 commits with its own flag, once.
    expect_ok(j.begin_run("a", "r1", 1));
    expect_ok(j.commit_reading("a", k_reading("r1", 1)));
    expect_ok(j.commit_run("a", "r1", 30.0, std::vector<analysis::Flag>{{"f1", "from r1"}}));
    EXPECT_EQ(flag_lines(j.flags("a").value()),
              (std::vector<std::string>{"f0: from r0", "f1: from r1"}));
}

TEST(JournalFlags, AppendFlagKeepsTheOrderRaisedPerSession) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("a")));
        expect_ok(j.create_session(make_session("b")));
        EXPECT_TRUE(j.flags("a").value().empty());
        expect_ok(j.append_flag("a", {"z_first", "raised before any run"}));
        expect_ok(j.begin_run("a", "r0", 0));
        expect_ok(j.commit_run("a", "r0", 5.0, std::vector<analysis::Flag>{{"m_run", "in r0"}}));
        expect_ok(j.append_flag("b", {"other", "session b"}));
        expect_ok(j.append_flag("a", {"a_last", "raised after r0"}));
        // The same finding twice is stored twice: collapsing repeats is the outputs' business.
        expect_ok(j.append_flag("a", {"a_last", "raised after r0"}));
        EXPECT_FALSE(j.append_flag("nobody", {"x", "no such session"}).ok());
    }
    auto j = open_ok(path);
    EXPECT_EQ(flag_lines(j.flags("a").value()),
              (std::vector<std::string>{"z_first: raised before any run", "m_run: in r0",
                                        "a_last: raised after r0", "a_last: raised after r0"}));
    EXPECT_EQ(flag_lines(j.flags("b").value()), (std::vector<std::string>{"other: session b"}));
    EXPECT_TRUE(j.flags("nobody").value().empty());
}

TEST(JournalReadings, TemperatureAndHumidityRoundTripIncludingNull) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        expect_ok(j.create_session(make_session("a")));
        expect_ok(j.begin_run("a", "r0", 0));
        auto both = k_reading("r0", 0);
        both.temperature_c = 20.125;
        both.humidity_pct = 45.5;
        auto t_only = k_reading("r0", 1);
        t_only.temperature_c = -3.75;  // a real station's sensor may read anything
        auto rh_only = k_reading("r0", 2);
        rh_only.humidity_pct = 0.0;  // zero is a value, not an absence
        const auto neither = k_reading("r0", 3);
        for (const auto& r : {both, t_only, rh_only, neither}) {
            expect_ok(j.commit_reading("a", r));
        }
        expect_ok(j.commit_run("a", "r0"));
    }
    auto j = open_ok(path);
    const auto rs = j.readings("a").value();
    ASSERT_EQ(rs.size(), 4U);
    EXPECT_EQ(rs[0].temperature_c, std::optional<double>{20.125});
    EXPECT_EQ(rs[0].humidity_pct, std::optional<double>{45.5});
    EXPECT_EQ(rs[1].temperature_c, std::optional<double>{-3.75});
    EXPECT_FALSE(rs[1].humidity_pct.has_value());
    EXPECT_FALSE(rs[2].temperature_c.has_value());
    EXPECT_EQ(rs[2].humidity_pct, std::optional<double>{0.0});
    EXPECT_FALSE(rs[3].temperature_c.has_value());
    EXPECT_FALSE(rs[3].humidity_pct.has_value());
}

TEST(JournalNames, StatesAndKindsRoundTrip) {
    EXPECT_EQ(to_string(SessionState::suspended), "suspended");
    EXPECT_EQ(parse_session_state("broken"), SessionState::broken);
    EXPECT_EQ(parse_session_state("Running"), std::nullopt);
    EXPECT_EQ(to_string(EventKind::confirm), "confirm");
    EXPECT_EQ(parse_event_kind("finish"), EventKind::finish);
    EXPECT_TRUE(is_final(SessionState::aborted));
    EXPECT_FALSE(is_final(SessionState::paused));
}

// --- the journal's own file (issue 14.7) ------------------------------------------------------

// `rm journal.sqlite*` under a running daemon: the commits went into the unlinked inode, and
// status showed readings that were gone after a restart. Now the write itself fails.
TEST(JournalFile, AWriteAfterTheFileIsDeletedFailsSayingSo) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.sqlite";
    auto j = open_ok(path);
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.check_file());
    for (const char* suffix : {"", "-wal", "-shm"}) {
        std::filesystem::remove(path.string() + suffix);
    }
    const auto e = j.append_event("s1", EventKind::step, "after rm");
    ASSERT_FALSE(e.ok());
    EXPECT_EQ(e.error().code, Errc::io);
    EXPECT_NE(e.error().message.find("deleted while the daemon had it open"), std::string::npos)
        << e.error().message;
    EXPECT_FALSE(j.check_file().ok());
}

TEST(JournalFile, AReplacedFileIsRefusedToo) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.sqlite";
    auto j = open_ok(path);
    expect_ok(j.create_session(make_session("s1")));
    // Another journal moved over its path (a restore from a backup, say): another inode.
    { auto other = open_ok(dir.path() / "other.sqlite"); }
    std::filesystem::rename(dir.path() / "other.sqlite", path);
    const auto r = j.set_state("s1", SessionState::paused, "x");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("was replaced"), std::string::npos) << r.error().message;
}

// An immutable file (chattr +i) opens read-only in SQLite without an error; the daemon came up
// and its sessions faulted later. Needs root and a file system with the attribute (ext4,
// tmpfs on recent kernels); skipped with the reason otherwise.
TEST(JournalFile, AnImmutableJournalIsRefusedAtOpen) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.sqlite";
    { auto j = open_ok(path); }
    const std::string chattr = "chattr +i '" + path.string() + "' 2>/dev/null";
    if (std::system(chattr.c_str()) != 0) {
        GTEST_SKIP() << "chattr +i is not possible here (not root, or no attribute support)";
    }
    const auto j = Journal::open(path);
    // Its status is of no use here, and glibc's warn_unused_result ignores a (void) cast.
    if (std::system(("chattr -i '" + path.string() + "'").c_str()) != 0) {
        ADD_FAILURE() << "chattr -i failed: the test's file stays immutable";
    }
    ASSERT_FALSE(j.ok());
    EXPECT_NE(j.error().message.find("is read-only"), std::string::npos) << j.error().message;
}

}  // namespace
}  // namespace gyrocal::journal
