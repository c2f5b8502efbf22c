// The rules of gyrocal preflight (issue 24 item 5), each on values worked out by hand in the
// comments, never read back from the code.
#include "gyrocal/preflight/checks.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace gyrocal::preflight {
namespace {

station::StandardIdentity standard(const std::string& role, const std::string& due) {
    return {role, "ACME", "T-1", "42", "C-1", "NIM", due};
}

// ---- dates ----

TEST(PreflightDates, UtcDateAndMinute) {
    // 2027-01-01 is 365 × 57 + 14 = 20819 days after 1970-01-01 (57 years, 14 of them leap:
    // 1972 … 2024), and 20819 × 86400 = 1 798 761 600 s.
    EXPECT_EQ(utc_date(1798761600.0), "2027-01-01");
    EXPECT_EQ(utc_date(1798761599.0), "2026-12-31");
    // + 7 h 20 min 44 s = 26444 s: 07:20 (the minute, floored).
    EXPECT_EQ(utc_minute(1798761600.0 + 26444.0), "2027-01-01 07:20 UTC");
}

TEST(PreflightStandards, DueBeforeThePlannedEndFails) {
    // A run that starts on 2026-12-31 at 20:00 and lasts 7 h 20 min ends on 2027-01-01: a
    // standard due 2026-12-31 is in date today but not at the end.
    const std::vector<station::StandardIdentity> s{standard("turntable", "2026-12-31"),
                                                   standard("environment", "2027-06-30")};
    const CheckLine l = check_standards(s, "2027-01-01");
    EXPECT_EQ(l.outcome, Outcome::fail);
    EXPECT_NE(l.reason.find("turntable ACME T-1 serial 42 is due 2026-12-31"), std::string::npos)
        << l.reason;
    EXPECT_EQ(l.reason.find("environment"), std::string::npos) << l.reason;
}

TEST(PreflightStandards, DueOnThePlannedEndDayPasses) {
    // Due 2027-01-01 means usable through that day (the start's own rule, due < today).
    const CheckLine l = check_standards({standard("turntable", "2027-01-01")}, "2027-01-01");
    EXPECT_EQ(l.outcome, Outcome::ok) << l.reason;
    EXPECT_NE(l.reason.find("1 standard in date"), std::string::npos) << l.reason;
}

TEST(PreflightStandards, NoDueDateIsNotApplicable) {
    EXPECT_EQ(check_standards({standard("turntable", "")}, "2027-01-01").outcome, Outcome::na);
    EXPECT_EQ(check_standards({}, "2027-01-01").outcome, Outcome::na);
}

// ---- disk ----

TEST(PreflightDisk, TheEstimateByHand) {
    // full.yaml's 249 readings: 249 × 4096 = 1 019 904 B; 3 documents × 4 MiB = 12 582 912 B;
    // sum 13 602 816, twice 27 205 632, + 64 MiB (67 108 864) = 94 314 496 B.
    EXPECT_EQ(bytes_needed(249), 94314496U);
    // No readings: 2 × 12 582 912 + 67 108 864 = 92 274 688.
    EXPECT_EQ(bytes_needed(0), 92274688U);
}

TEST(PreflightDisk, OneByteShortFails) {
    EXPECT_EQ(check_disk("the journal's folder /j", 94314496U, 249).outcome, Outcome::ok);
    const CheckLine l = check_disk("the journal's folder /j", 94314495U, 249);
    EXPECT_EQ(l.outcome, Outcome::fail);
    // 94 314 496 B / 1 048 576 = 89.94… MiB.
    EXPECT_NE(l.reason.find("89.9 MiB"), std::string::npos) << l.reason;
    EXPECT_NE(l.reason.find("/j"), std::string::npos) << l.reason;
}

TEST(PreflightDisk, AnAlmostFullTmpfs) {
    // 8 MiB with 7 MiB used: 1.0 MiB free.
    const CheckLine l = check_disk("the journal's folder", 1U << 20U, 12);
    EXPECT_EQ(l.outcome, Outcome::fail);
    EXPECT_NE(l.reason.find("has 1.0 MiB free"), std::string::npos) << l.reason;
}

// ---- clock ----

TEST(PreflightClock, TimedatectlOutput) {
    EXPECT_EQ(parse_ntp_synchronized("NTPSynchronized=yes\n"), true);
    EXPECT_EQ(parse_ntp_synchronized("NTPSynchronized=no\n"), false);
    EXPECT_EQ(parse_ntp_synchronized("yes"), true);
    EXPECT_EQ(parse_ntp_synchronized("maybe"), std::nullopt);
    EXPECT_EQ(parse_ntp_synchronized(""), std::nullopt);
}

TEST(PreflightClock, Outcomes) {
    EXPECT_EQ(check_clock({true, "timedatectl", ""}).outcome, Outcome::ok);
    const CheckLine no = check_clock({false, "adjtimex STA_UNSYNC", ""});
    EXPECT_EQ(no.outcome, Outcome::fail);
    EXPECT_NE(no.reason.find("not synchronised (adjtimex STA_UNSYNC)"), std::string::npos);
    EXPECT_EQ(check_clock({std::nullopt, "timedatectl", "no such command"}).outcome, Outcome::fail);
}

// ---- the environment now ----

TEST(PreflightEnvironment, TheBandAndTheHumidity) {
    const double t = 1.0e9;
    EXPECT_EQ(check_environment_now(EnvironmentSample{t, 21.0, 45.0}).outcome, Outcome::ok);
    EXPECT_EQ(check_environment_now(EnvironmentSample{t, 21.01, 45.0}).outcome, Outcome::fail);
    EXPECT_EQ(check_environment_now(EnvironmentSample{t, 19.0, 30.0}).outcome, Outcome::ok);
    EXPECT_EQ(check_environment_now(EnvironmentSample{t, 20.0, 29.9}).outcome, Outcome::fail);
    EXPECT_EQ(check_environment_now(EnvironmentSample{t, 20.0, 75.1}).outcome, Outcome::fail);
    EXPECT_EQ(check_environment_now(std::nullopt).outcome, Outcome::na);
}

// ---- the soak (clause 6.2: (20 ± 1) °C, at most 1 °C/h, 4 h) ----

// One sample a minute from `from_s` to `to_s` before `now`, of temperature f(age_s).
template <class F>
std::vector<EnvironmentSample> minutes(double now, double from_s, double to_s, F f) {
    std::vector<EnvironmentSample> out;
    for (double age = from_s; age >= to_s; age -= 60.0) {
        out.push_back({now - age, f(age), 45.0});
    }
    return out;
}

constexpr double kNow = 1.8e9;

TEST(PreflightSoak, FourSteadyHoursPass) {
    // 20.0 °C plus a slow 0.2 °C/h rise: 4 h 10 min of minutes, 20.0 … 20.83 °C; within any
    // hour it changes 0.2 °C.
    auto h = minutes(kNow, 15000.0, 0.0,
                     [](double age) { return 20.0 + 0.2 * (15000.0 - age) / 3600.0; });
    const CheckLine l = check_soak(h, kNow, true);
    EXPECT_EQ(l.outcome, Outcome::ok) << l.reason;
    EXPECT_NE(l.reason.find("at most 0.20 °C within an hour"), std::string::npos) << l.reason;
}

TEST(PreflightSoak, LeftTheBandThreeHoursBefore) {
    // 21.4 °C for the ten minutes from 3 h ago: the first sample outside is 10 800 s old.
    auto h = minutes(kNow, 15000.0, 0.0,
                     [](double age) { return (age <= 10800.0 && age > 10200.0) ? 21.4 : 20.0; });
    const CheckLine l = check_soak(h, kNow, true);
    EXPECT_EQ(l.outcome, Outcome::fail);
    EXPECT_NE(l.reason.find("left (20 ± 1) °C 3 h 00 min ago"), std::string::npos) << l.reason;
    EXPECT_NE(l.reason.find("21.40 °C"), std::string::npos) << l.reason;
}

TEST(PreflightSoak, AnExcursionBeforeTheSoakDoesNotCount) {
    // 22 °C 5 h ago (18 000 s), steady since: outside the 4 h window.
    auto h = minutes(kNow, 20000.0, 0.0, [](double age) { return age > 17000.0 ? 22.0 : 20.0; });
    EXPECT_EQ(check_soak(h, kNow, true).outcome, Outcome::ok);
}

TEST(PreflightSoak, TooFastAChangeInsideTheBand) {
    // 19.2 °C, then 20.8 °C from 2 h ago on: a 1.6 °C step, inside the band but more than
    // 1 °C within an hour.
    auto h = minutes(kNow, 15000.0, 0.0, [](double age) { return age > 7200.0 ? 19.2 : 20.8; });
    const CheckLine l = check_soak(h, kNow, true);
    EXPECT_EQ(l.outcome, Outcome::fail);
    EXPECT_NE(l.reason.find("changed 1.60 °C within an hour"), std::string::npos) << l.reason;
}

TEST(PreflightSoak, ADriftOfOneDegreeAnHourIsAllowed) {
    // The rate's edge: a sawtooth between 19.5 and 20.5 °C (inside the band) rising 1.0 °C
    // over an hour and falling over the next passes; the same with 1.02 °C fails. Samples
    // every 10 min, within the 600 s gap allowed.
    std::vector<EnvironmentSample> ok;
    std::vector<EnvironmentSample> bad;
    for (double age = 14400.0; age >= 0.0; age -= 600.0) {
        // A sawtooth of period 2 h: up 1.0 °C over an hour, down over the next.
        const double phase = std::fmod(14400.0 - age, 7200.0);
        const double up = phase <= 3600.0 ? phase / 3600.0 : (7200.0 - phase) / 3600.0;
        ok.push_back({kNow - age, 19.5 + 1.0 * up, 45.0});
        bad.push_back({kNow - age, 19.5 + 1.02 * up, 45.0});
    }
    EXPECT_EQ(check_soak(ok, kNow, true).outcome, Outcome::ok) << check_soak(ok, kNow, true).reason;
    EXPECT_EQ(check_soak(bad, kNow, true).outcome, Outcome::fail);
}

TEST(PreflightSoak, CoverageAndGaps) {
    // Only 3 h of history: covers 3 h of the 4 h.
    auto three = minutes(kNow, 10800.0, 0.0, [](double) { return 20.0; });
    const CheckLine l = check_soak(three, kNow, true);
    EXPECT_EQ(l.outcome, Outcome::fail);
    EXPECT_NE(l.reason.find("covers only the last 3 h 00 min of the 4 h 00 min"), std::string::npos)
        << l.reason;
    // A 20 min hole 2 h ago (the daemon was down): 20 min between two samples.
    auto holed = minutes(kNow, 15000.0, 0.0, [](double) { return 20.0; });
    std::erase_if(holed, [](const EnvironmentSample& s) {
        return s.unix_s > kNow - 8400.0 && s.unix_s < kNow - 7200.0;
    });
    EXPECT_EQ(check_soak(holed, kNow, true).outcome, Outcome::fail);
    // The last sample 11 min old: not watched now.
    auto stale = minutes(kNow, 15000.0, 660.0, [](double) { return 20.0; });
    EXPECT_EQ(check_soak(stale, kNow, true).outcome, Outcome::fail);
    // No history at all, and none kept here.
    EXPECT_EQ(check_soak({}, kNow, true).outcome, Outcome::fail);
    const CheckLine none = check_soak({}, kNow, false);
    EXPECT_EQ(none.outcome, Outcome::fail);
    EXPECT_NE(none.reason.find("no environment history here"), std::string::npos);
}

TEST(PreflightReport, PassesWithoutAFailure) {
    Report r;
    r.lines = {{"end", Outcome::ok, "x"}, {"environment", Outcome::na, "no sensor"}};
    EXPECT_TRUE(r.passed());
    r.lines.push_back({"clock", Outcome::fail, "not synchronised"});
    EXPECT_FALSE(r.passed());
    EXPECT_EQ(r.failures(), "clock: not synchronised");
    EXPECT_EQ(r.text(),
              "ok    end          x\nn/a   environment  no sensor\nFAIL  clock        not "
              "synchronised\n");
}

TEST(PreflightEnd, PlannedEnd) {
    // 2027-01-01 00:00 UTC + 26 444 s = 07:20:44.
    const CheckLine l = check_planned_end(1798761600.0, 26444.0);
    EXPECT_EQ(l.reason, "2027-01-01 07:20 UTC, in 7 h 21 min (the plan's estimate)");
}

}  // namespace
}  // namespace gyrocal::preflight
