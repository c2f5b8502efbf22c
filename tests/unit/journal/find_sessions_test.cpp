// The past sessions' query (issue 25 item 4): Journal::find_sessions over 200 sessions made by
// the journal's own API, each filter and the paging checked against counts worked out from how
// the sessions were made (not from the query's own output).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::test {
namespace {

using journal::SessionQuery;

// Session n (0–199): serial SN-%03d, created 2026-01-(1 + n / 20) at 10:00:(n % 20) UTC, so
// ten days of twenty; customer "Acme" for even n, "Borealis" for odd; station bench-a for n
// below 50, else sim; finished but every tenth aborted.
std::string two(int v) {
    char b[8];
    std::snprintf(b, sizeof b, "%02d", v);
    return b;
}

Journal two_hundred(const std::filesystem::path& path) {
    auto j = open_ok(path);
    for (int n = 0; n < 200; ++n) {
        char serial[16];
        std::snprintf(serial, sizeof serial, "SN-%03d", n);
        auto r = make_session("s" + std::to_string(n),
                              n % 10 == 0 ? SessionState::aborted : SessionState::finished,
                              "2026-01-" + two(1 + n / 20) + "T10:00:" + two(n % 20) + "Z");
        r.instrument_serial = serial;
        r.customer_name = n % 2 == 0 ? "Acme Optics" : "Borealis";
        r.station_file = n < 50 ? "stations/bench-a.yaml" : "/etc/gyrocal/sim.yaml";
        expect_ok(j.create_session(r));
    }
    return j;
}

TEST(FindSessions, ASerialAmongTwoHundred) {
    TempDir dir;
    const auto j = two_hundred(dir.path() / "journal.db");
    SessionQuery q;
    q.instrument_serial = "sn-137";  // ASCII case ignored
    auto page = j.find_sessions(q).value();
    ASSERT_EQ(page.total, 1U);
    ASSERT_EQ(page.sessions.size(), 1U);
    EXPECT_EQ(page.sessions[0].id, "s137");
    EXPECT_EQ(page.sessions[0].customer_name, "Borealis");  // 137 is odd
    // "SN-12" is in SN-120 … SN-129 only: ten.
    q.instrument_serial = "SN-12";
    EXPECT_EQ(j.find_sessions(q).value().total, 10U);
    // A '%' is a character, not a wildcard: no serial holds one.
    q.instrument_serial = "%";
    EXPECT_EQ(j.find_sessions(q).value().total, 0U);
}

TEST(FindSessions, PagesAreNewestFirstAndCountTheWhole) {
    TempDir dir;
    const auto j = two_hundred(dir.path() / "journal.db");
    SessionQuery q;
    q.limit = 50;
    q.offset = 150;
    const auto page = j.find_sessions(q).value();
    EXPECT_EQ(page.total, 200U);
    ASSERT_EQ(page.sessions.size(), 50U);
    // Newest first: position p is session 199 - p, so 150 … 199 are s49 … s0.
    EXPECT_EQ(page.sessions.front().id, "s49");
    EXPECT_EQ(page.sessions.back().id, "s0");
    q.offset = 190;
    EXPECT_EQ(j.find_sessions(q).value().sessions.size(), 10U);
    q.offset = 400;
    EXPECT_TRUE(j.find_sessions(q).value().sessions.empty());
}

TEST(FindSessions, EveryFilterMustHold) {
    TempDir dir;
    const auto j = two_hundred(dir.path() / "journal.db");
    SessionQuery q;
    q.state = "aborted";  // n = 0, 10, …, 190
    EXPECT_EQ(j.find_sessions(q).value().total, 20U);
    q.station = "bench-a";  // and n < 50: 0, 10, 20, 30, 40
    EXPECT_EQ(j.find_sessions(q).value().total, 5U);
    q = {};
    q.date = "2026-01-03";  // n = 40 … 59
    EXPECT_EQ(j.find_sessions(q).value().total, 20U);
    q.customer = "acme";  // and even: 40, 42, …, 58
    EXPECT_EQ(j.find_sessions(q).value().total, 10U);
    q.station = "sim";  // and n >= 50: 50, 52, …, 58
    EXPECT_EQ(j.find_sessions(q).value().total, 5U);
    q.station = "sim.yaml";  // the stem, not the file name
    EXPECT_EQ(j.find_sessions(q).value().total, 0U);
}

}  // namespace
}  // namespace gyrocal::test
