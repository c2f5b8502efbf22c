// The journal's hash chain per session and its issued certificates (issue 12, ISO/IEC 17025 7.5
// and 7.8.8). Tampering is done as an auditor would fear it: raw SQL through a second SQLite
// connection, behind the journal's back.

#include <gtest/gtest.h>
#include <sqlite3.h>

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

using analysis::Item;
using gyrocal::test::expect_ok;
using gyrocal::test::k_reading;
using gyrocal::test::open_ok;
using namespace chain_test;

// --- the encoding, against hand-written bytes and sha256sum ------------------------------------

TEST(JournalChain, TheCanonicalBytesAreLengthPrefixedFields) {
    const std::string bytes = chain_bytes("flags", {{"id", {'I', "7"}},
                                                    {"run_key", {'N', ""}},
                                                    {"code", {'T', "a:b"}},
                                                    {"t_s", {'R', "1.5"}},
                                                    {"pdf", {'B', std::string("\0\1", 2)}}});
    // 64 characters, then the blob's two bytes 0 and 1.
    EXPECT_EQ(bytes, std::string("T5:flagsT2:idI1:7T7:run_keyN0:T4:codeT3:a:bT3:t_sR3:1.5T3:pdfB2:"
                                 "\0\1",
                                 66));
    // printf '%064dabc' 0 | sha256sum
    EXPECT_EQ(chain_link(std::string(64, '0'), "abc"),
              "b64374d04ef9c4f39fddb1e0d6be38a0130f6c057fc0f4ee467ea0e18bc758f1");
}

// Link 0 is the session's identity, link 1 its first event: both recomputed here from the bytes
// written out by hand.
TEST(JournalChain, TheFirstLinksAreTheHashesOfTheirBytesWrittenOutByHand) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    expect_ok(j.create_session(make_session("s1")));
    const auto e = j.append_event("s1", EventKind::start, "", 0.0).value();

    const std::string identity =
        "T8:sessions"
        "T2:idT2:s1"
        "T12:station_fileT17:stations/sim.yaml"
        "T14:station_sha256T64:" +
        std::string(64, 'a') +
        "T16:station_snapshotT13:station: sim\n"
        "T14:procedure_fileT20:procedures/full.yaml"
        "T16:procedure_sha256T64:" +
        std::string(64, 'b') +
        "T18:procedure_snapshotT16:procedure: full\n"
        "T16:instrument_modelT6:GG-100"
        "T17:instrument_serialT4:SN42"
        "T8:operatorT3:ada"
        "T10:unattendedI1:1"
        "T10:created_atT20:2024-01-01T00:00:00Z"
        "T23:instrument_manufacturerT0:"
        "T13:customer_nameT0:"
        "T16:customer_addressT0:"
        "T15:laboratory_fileT0:"
        "T19:laboratory_snapshotT0:"
        "T9:overridesT0:"
        "T8:languageT5:zh-en";
    const std::string genesis = sha256_hex(std::string(64, '0') + identity);
    EXPECT_EQ(query_text(path, "SELECT chain_genesis FROM sessions WHERE id = 's1'"), genesis);

    ASSERT_EQ(e.wall_time.size(), 24U);  // 2024-05-01T12:34:56.789Z
    const std::string event =
        "T6:events"
        "T2:idI1:1"
        "T10:session_idT2:s1"
        "T3:seqI1:1"
        "T4:kindT5:start"
        "T6:reasonT0:"
        "T14:station_time_sR1:0"
        "T9:wall_timeT24:" +
        e.wall_time + "T9:chain_seqI1:1";
    const std::string link1 = sha256_hex(genesis + event);
    EXPECT_EQ(query_text(path, "SELECT chain_hash FROM events WHERE id = 1"), link1);
    EXPECT_EQ(query_text(path, "SELECT chain_head_hash FROM sessions WHERE id = 's1'"), link1);
    EXPECT_EQ(query_text(path, "SELECT chain_head_seq FROM sessions WHERE id = 's1'"), "1");
}

// --- verify ----------------------------------------------------------------------------------

TEST(JournalChain, IsIntactAfterASessionWithEveryKindOfRow) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    full_session(j);
    full_session(j, "s2");  // a second session's chain is its own
    const auto r = verify_ok(j, "s1");
    EXPECT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.rows, kLinks);
    EXPECT_EQ(r.describe(),
              "journal chain of session s1: 15 rows, intact; unsigned (no head is signed)");
    EXPECT_TRUE(verify_ok(j, "s2").ok());
    EXPECT_FALSE(j.verify("nobody").ok());
}

TEST(JournalChain, AnUpdatedReadingIsNamedAsAltered) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    const std::string id = query_text(path, "SELECT id FROM readings WHERE reading_index = 1");
    tamper(path, "UPDATE readings SET gyro_counts = 1002 WHERE reading_index = 1");
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->table, "readings");
    EXPECT_EQ(std::to_string(r.first_bad->rowid), id);
    EXPECT_EQ(r.first_bad->chain_seq, 3);  // reading 1 is the third link
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::altered);
    EXPECT_EQ(r.describe(),
              "readings row " + id + " (chain 3): altered: its content no longer matches its hash");
}

TEST(JournalChain, ADeletedMiddleRowIsAGapNamingTheRowAfterIt) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    // Link 7 is the turntable's statistics; link 8, the gyro's, comes after the gap.
    const std::string after =
        query_text(path, "SELECT id FROM device_stats WHERE role = 'gyro' AND session_id = 's1'");
    tamper(path, "DELETE FROM device_stats WHERE role = 'turntable' AND session_id = 's1'");
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::removed);
    EXPECT_EQ(r.first_bad->missing_seq, 7);
    EXPECT_EQ(r.first_bad->table, "device_stats");
    EXPECT_EQ(r.first_bad->chain_seq, 8);
    EXPECT_EQ(r.describe(),
              "device_stats row " + after + " (chain 8): removed: chain 7 before it is missing");
}

TEST(JournalChain, DeletingTheLastRowIsAHeadMismatch) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    tamper(path, "DELETE FROM events WHERE kind = 'issue'");  // link 15
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::head_mismatch);
    EXPECT_EQ(r.first_bad->table, "sessions");
    EXPECT_EQ(r.describe(),
              "sessions row 's1' (chain head 15): head mismatch: the session's head is chain 15 "
              "but its rows end at chain 14 (the rows after it were removed)");
}

TEST(JournalChain, AnEditedStationSnapshotIsDetected) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    tamper(path, "UPDATE sessions SET station_snapshot = 'station: other\n' WHERE id = 's1'");
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->table, "sessions");
    EXPECT_EQ(r.first_bad->chain_seq, 0);
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::altered);
    // The session's state is not chained: changing it is no tampering.
    tamper(path,
           "UPDATE sessions SET station_snapshot = 'station: sim\n', state_reason = 'x' WHERE id "
           "= 's1'");
    EXPECT_TRUE(verify_ok(j, "s1").ok());
}

TEST(JournalChain, ARowWithoutALinkOrADuplicateSeqIsAdded) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    auto j = open_ok(path);
    full_session(j);
    tamper(path,
           "INSERT INTO flags (session_id, run_key, code, message) VALUES ('s1', NULL, 'x', 'y')");
    auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::added);
    EXPECT_EQ(r.first_bad->table, "flags");
    EXPECT_FALSE(r.first_bad->chain_seq.has_value());
    tamper(path, "DELETE FROM flags WHERE code = 'x'");
    ASSERT_TRUE(verify_ok(j, "s1").ok());
    // A copy of link 6 (the environment flag) under a new id.
    tamper(path,
           "INSERT INTO flags (session_id, run_key, code, message, chain_seq, chain_hash) SELECT "
           "session_id, run_key, code, message, chain_seq, chain_hash FROM flags WHERE chain_seq "
           "= 6 AND session_id = 's1'");
    r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::added);
    EXPECT_EQ(r.first_bad->chain_seq, 6);
    EXPECT_NE(r.describe().find("a second row with chain 6"), std::string::npos) << r.describe();
}

TEST(JournalChain, ADiscardedRunKeepsTheChainIntact) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.begin_run("s1", "r0", 0));
    expect_ok(j.commit_reading("s1", k_reading("r0", 0)));                       // 1
    ASSERT_TRUE(j.append_event("s1", EventKind::fault, "turntable lost").ok());  // 2
    expect_ok(j.commit_reading("s1", k_reading("r0", 1)));                       // 3
    // 1 and 3 keep their places; their tombstones are links 4 and 5 (issue 30 item 1).
    ASSERT_EQ(j.discard_uncommitted_run("s1", "r0").value(), 2U);
    ASSERT_TRUE(j.append_event("s1", EventKind::resume, "redo run r0").ok());  // 6
    expect_ok(j.begin_run("s1", "r0", 0));                                     // no link
    const auto r = verify_ok(j, "s1");
    EXPECT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.rows, 6);
    EXPECT_EQ(r.discarded, 2);
}

TEST(JournalChain, AReadOnlyOpenVerifiesAndWritesNothing) {
    test::TempDir dir;
    const auto path = dir.path() / "journal.db";
    {
        auto j = open_ok(path);
        full_session(j);
    }
    auto ro = Journal::open_read_only(path);
    ASSERT_TRUE(ro.ok()) << ro.error().describe();
    EXPECT_TRUE(verify_ok(ro.value(), "s1").ok());
    EXPECT_FALSE(ro.value().append_event("s1", EventKind::step, "x").ok());
    EXPECT_FALSE(Journal::open_read_only(dir.path() / "none.db").ok());
}

// A journal of schema 3, built from release 0.1's schema (tests/data/journal-v1.sql) and the
// migrations to 2 and 3 as they were written, with rows of every kind: opening it migrates to 4,
// which links the old rows in the order written, and on to 5.
TEST(JournalChain, MigratingASchemaThreeJournalYieldsAnIntactChain) {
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
    const std::string to_v3 = R"sql(
ALTER TABLE runs ADD COLUMN end_station_time_s REAL;
ALTER TABLE readings ADD COLUMN temperature_c REAL;
ALTER TABLE readings ADD COLUMN humidity_pct REAL;
CREATE TABLE flags (id INTEGER PRIMARY KEY, session_id TEXT NOT NULL REFERENCES sessions (id),
    run_key TEXT, code TEXT NOT NULL, message TEXT NOT NULL);
CREATE TABLE device_stats (id INTEGER PRIMARY KEY, session_id TEXT NOT NULL REFERENCES sessions (id),
    run_key TEXT NOT NULL, role TEXT NOT NULL, device TEXT NOT NULL, requests INTEGER NOT NULL,
    errors INTEGER NOT NULL, timeouts INTEGER NOT NULL, retries INTEGER NOT NULL,
    reconnects INTEGER NOT NULL, frames_lost INTEGER NOT NULL, frames_duplicate INTEGER NOT NULL,
    frames_late INTEGER NOT NULL, garbage INTEGER NOT NULL, bad_checksums INTEGER NOT NULL,
    last_error TEXT NOT NULL);
CREATE INDEX device_stats_by_session ON device_stats (session_id, id);
ALTER TABLE readings ADD COLUMN flags TEXT;
PRAGMA user_version = 3;
INSERT INTO sessions VALUES ('old', 'finished', 's.yaml', 'h', 'snap', 'p.yaml', 'h', 'snap', 'M',
    'SN', 'op', 0, '2026-01-01T00:00:00Z', '2026-01-01T00:10:00Z', '', NULL);
INSERT INTO events (session_id, seq, kind, reason, wall_time)
    VALUES ('old', 1, 'start', '', '2026-01-01T00:00:01.000Z');
INSERT INTO runs VALUES ('old', 'r0', 0, 'committed', '2026-01-01T00:00:02.000Z',
    '2026-01-01T00:00:05.000Z', 5.0);
INSERT INTO readings (session_id, run_key, reading_index, trigger_id, host_time, item, t_s,
    gyro_deg) VALUES ('old', 'r0', 0, 7, '2026-01-01T00:00:03.000Z', 'Bs', 1.5, 0.25);
INSERT INTO flags (session_id, run_key, code, message) VALUES ('old', 'r0', 'environment', 'hot');
INSERT INTO device_stats VALUES (NULL, 'old', 'r0', 'gyro', 'g', 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, '');
INSERT INTO flags (session_id, run_key, code, message) VALUES ('old', NULL, 'pause', 'paused');
INSERT INTO events (session_id, seq, kind, reason, wall_time)
    VALUES ('old', 2, 'finish', 'done', '2026-01-01T00:10:00.000Z');
)sql";
    tamper(path, v1 + to_v3);
    auto j = open_ok(path);
    EXPECT_EQ(j.schema_version().value(), kSchemaVersion);
    const auto s = j.session("old").value();
    EXPECT_EQ(s.language, "zh-en");
    EXPECT_EQ(s.customer_name, "");
    const auto r = verify_ok(j, "old");
    EXPECT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.rows, 7);  // 2 events, 1 run, 1 reading, 2 flags, 1 device
    // In the order written: start, the reading, the run's commit, its flag, its device, the flag
    // between runs, finish.
    const auto seq = [&](const std::string& sql) { return query_text(path, sql); };
    EXPECT_EQ(seq("SELECT chain_seq FROM events WHERE kind = 'start'"), "1");
    EXPECT_EQ(seq("SELECT chain_seq FROM readings"), "2");
    EXPECT_EQ(seq("SELECT chain_seq FROM runs"), "3");
    EXPECT_EQ(seq("SELECT chain_seq FROM flags WHERE code = 'environment'"), "4");
    EXPECT_EQ(seq("SELECT chain_seq FROM device_stats"), "5");
    EXPECT_EQ(seq("SELECT chain_seq FROM flags WHERE code = 'pause'"), "6");
    EXPECT_EQ(seq("SELECT chain_seq FROM events WHERE kind = 'finish'"), "7");
    // New rows go on the migrated chain.
    ASSERT_TRUE(j.append_event("old", EventKind::reanalyse, "results recomputed").ok());
    EXPECT_EQ(verify_ok(j, "old").rows, 8);
    tamper(path, "UPDATE readings SET gyro_deg = 0.5");
    EXPECT_EQ(verify_ok(j, "old").first_bad->chain_seq, 2);
}

// --- issued certificates -----------------------------------------------------------------------

IssuedCertificate certificate(const std::string& session, std::int64_t serial,
                              const std::string& number) {
    IssuedCertificate c;
    c.serial = serial;
    c.number = number;
    c.session_id = session;
    c.signatory = "Grace Hopper";
    c.signatory_function = "technical manager";
    c.issued_by = "ada";
    c.pdf = {'%', 'P', 'D', 'F'};
    c.xml = "<dcc/>";
    return c;
}

TEST(JournalIssued, IsStoredWithAnIssueEventAndCorrectionsReplaceIt) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    EXPECT_EQ(j.next_certificate_serial().value(), 1);
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.set_state("s1", SessionState::finished, "done"));
    EXPECT_EQ(j.current_issued("s1").value(), std::nullopt);

    const auto first = j.store_issued(certificate("s1", 1, "GC-0001"));
    ASSERT_TRUE(first.ok()) << first.error().describe();
    EXPECT_FALSE(first.value().issued_at.empty());
    EXPECT_EQ(j.next_certificate_serial().value(), 2);
    auto amended = certificate("s1", 2, "GC-0002");
    amended.replaces = "GC-0001";
    amended.correction = "amendment";
    amended.reason = "customer address misspelt";
    ASSERT_TRUE(j.store_issued(amended).ok());

    const auto all = j.issued("s1").value();
    ASSERT_EQ(all.size(), 2U);
    EXPECT_EQ(all[0].number, "GC-0001");
    EXPECT_EQ(all[0].pdf, (std::vector<std::uint8_t>{'%', 'P', 'D', 'F'}));
    EXPECT_EQ(all[0].xml, "<dcc/>");
    EXPECT_EQ(all[1].replaces, "GC-0001");
    EXPECT_EQ(j.current_issued("s1").value()->number, "GC-0002");

    const auto ev = j.events("s1").value();
    ASSERT_EQ(ev.size(), 2U);
    EXPECT_EQ(ev[0].kind, EventKind::issue);
    EXPECT_EQ(ev[0].reason, "certificate GC-0001 issued by ada");
    EXPECT_EQ(ev[1].reason,
              "certificate GC-0002 (amendment of GC-0001) issued by ada: customer address "
              "misspelt");
    EXPECT_EQ(verify_ok(j, "s1").rows, 4);  // two certificates, two events
}

TEST(JournalIssued, RefusesWhatDoesNotFit) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    expect_ok(j.create_session(make_session("run")));  // running
    expect_ok(j.create_session(make_session("s1")));
    expect_ok(j.create_session(make_session("s2")));
    expect_ok(j.set_state("s1", SessionState::finished, "done"));
    expect_ok(j.set_state("s2", SessionState::finished, "done"));
    ASSERT_TRUE(j.store_issued(certificate("s1", 1, "GC-1")).ok());
    ASSERT_TRUE(j.store_issued(certificate("s2", 2, "GC-2")).ok());

    const auto refused = [&](const IssuedCertificate& c, const std::string& why) {
        const auto r = j.store_issued(c);
        ASSERT_FALSE(r.ok()) << why;
        EXPECT_EQ(r.error().code, Errc::invalid_state) << why;
        EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
    };
    refused(certificate("run", 3, "GC-3"), "the session is running");
    refused(certificate("nobody", 3, "GC-3"), "no session 'nobody'");
    refused(certificate("s1", 2, "GC-3"), "serial 2 is taken");  // the race: retry
    refused(certificate("s1", 3, "GC-2"), "the number is taken");
    auto c = certificate("s1", 3, "GC-3");
    c.replaces = "GC-9";
    c.correction = "substitution";
    c.reason = "wrong serial";
    refused(c, "no certificate issued for this session");
    c.replaces = "GC-2";  // s2's
    refused(c, "no certificate issued for this session");
    c.replaces = "GC-1";
    c.reason = "";
    refused(c, "a correction needs a reason");
    c.reason = "wrong serial";
    ASSERT_TRUE(j.store_issued(c).ok());
    auto again = certificate("s1", 4, "GC-4");
    again.replaces = "GC-1";
    again.correction = "amendment";
    again.reason = "again";
    refused(again, "'GC-1' is already replaced by 'GC-3'");
    EXPECT_EQ(j.issued("s1").value().size(), 2U);
    EXPECT_EQ(j.events("s1").value().size(), 2U);  // a refusal leaves no event
}

TEST(JournalNames, TheNewEventKindsRoundTrip) {
    for (const auto k : {EventKind::override, EventKind::issue, EventKind::reanalyse}) {
        EXPECT_EQ(parse_event_kind(to_string(k)), k);
    }
    EXPECT_EQ(to_string(EventKind::override), "override");
    EXPECT_EQ(to_string(EventKind::issue), "issue");
    EXPECT_EQ(to_string(EventKind::reanalyse), "reanalyse");
}

TEST(JournalSessions, TheNewSessionFieldsRoundTrip) {
    test::TempDir dir;
    auto j = open_ok(dir.path() / "journal.db");
    auto rec = make_session("s1");
    rec.instrument_manufacturer = "Acme Optics";
    rec.customer_name = "Institute of Navigation";
    rec.customer_address = "1 Road\nCity";
    rec.laboratory_file = "lab.yaml";
    rec.laboratory_snapshot = "laboratory: x\n";
    rec.overrides = "rest shortened: customer's request";
    rec.language = "en";
    expect_ok(j.create_session(rec));
    const auto back = j.session("s1").value();
    EXPECT_EQ(back.instrument_manufacturer, "Acme Optics");
    EXPECT_EQ(back.customer_name, "Institute of Navigation");
    EXPECT_EQ(back.customer_address, "1 Road\nCity");
    EXPECT_EQ(back.laboratory_file, "lab.yaml");
    EXPECT_EQ(back.laboratory_snapshot, "laboratory: x\n");
    EXPECT_EQ(back.overrides, "rest shortened: customer's request");
    EXPECT_EQ(back.language, "en");
}

}  // namespace
}  // namespace gyrocal::journal
