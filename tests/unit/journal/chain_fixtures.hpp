#pragma once
// What the chain's tests share (chain_test.cpp, tombstone_test.cpp): a session at a fixed
// creation time, raw SQL through a second SQLite connection (tampering behind the journal's
// back, as an auditor would fear it), and a finished session with every kind of chained row.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "journal_fixtures.hpp"

namespace gyrocal::journal::chain_test {

using gyrocal::test::expect_ok;
using gyrocal::test::k_reading;

// A fixed creation time: the links' hashes below are worked out over it.
inline SessionRecord make_session(const std::string& id) {
    return test::make_session(id, SessionState::running, "2024-01-01T00:00:00Z");
}

// Runs `sql` on the file through a connection of its own.
inline void tamper(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    char* message = nullptr;
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
    const std::string text = message != nullptr ? message : "";
    sqlite3_free(message);
    sqlite3_close(db);
    ASSERT_EQ(rc, SQLITE_OK) << sql << ": " << text;
}

inline std::string query_text(const std::filesystem::path& path, const std::string& sql) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    sqlite3_stmt* s = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sql;
    std::string out;
    if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0) != nullptr) {
        out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    }
    sqlite3_finalize(s);
    sqlite3_close(db);
    return out;
}

// A finished session with every kind of chained row. Its links, in the order written:
//  1 start event; 2-4 readings 0..2 of r0; 5 run r0's commit; 6 its flag; 7-8 its two devices'
//  statistics; 9 a flag between runs; 10-11 readings 3..4 of r1; 12 run r1's commit; 13 finish
//  event; 14 the issued certificate; 15 its issue event. 15 links.
inline constexpr std::int64_t kLinks = 15;

inline void full_session(Journal& j, const std::string& id = "s1") {
    expect_ok(j.create_session(make_session(id)));
    ASSERT_TRUE(j.append_event(id, EventKind::start, "", 0.0).ok());
    expect_ok(j.begin_run(id, "r0", 0));
    for (int i = 0; i < 3; ++i) {
        expect_ok(j.commit_reading(id, k_reading("r0", i)));
    }
    drivers::DeviceStats table;
    table.requests = 12;
    table.retries = 1;
    drivers::DeviceStats gyro;
    gyro.requests = 4;
    gyro.frames_lost = 2;
    const std::vector<RunDeviceStats> stats{{"r0", "turntable", "table", table},
                                            {"r0", "gyro", "gyro", gyro}};
    const std::vector<analysis::Flag> flags{{"environment", "21.6 °C"}};
    expect_ok(j.commit_run(id, "r0", 30.0, flags, stats));
    expect_ok(j.append_flag(id, {"pause", "paused between runs"}));
    expect_ok(j.begin_run(id, "r1", 1));
    for (int i = 3; i < 5; ++i) {
        expect_ok(j.commit_reading(id, k_reading("r1", i)));
    }
    expect_ok(j.commit_run(id, "r1", 60.0));
    ASSERT_TRUE(j.append_event(id, EventKind::finish, "all runs committed", 60.0).ok());
    expect_ok(j.set_state(id, SessionState::finished, "all runs committed"));
    IssuedCertificate c;
    c.serial = j.next_certificate_serial().value();
    c.number = "GC-" + std::to_string(c.serial);
    c.session_id = id;
    c.signatory = "Grace Hopper";
    c.signatory_function = "technical manager";
    c.issued_by = "ada";
    c.pdf = {'%', 'P', 'D', 'F'};
    ASSERT_TRUE(j.store_issued(c).ok());
}

inline ChainReport verify_ok(const Journal& j, const std::string& id) {
    auto r = j.verify(id);
    if (!r) {
        throw std::runtime_error(r.error().describe());
    }
    return std::move(r).value();
}

}  // namespace gyrocal::journal::chain_test
