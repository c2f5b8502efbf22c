// The alerts' rate limit in virtual time (docs/console.md "Alerts"): at most per_minute alerts of a
// session in any 60 s, summaries included, and what is held back counted in one summary.
#include "gyrocal/alerts/debouncer.hpp"

#include <gtest/gtest.h>

namespace gyrocal::alerts {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;
const Debouncer::TimePoint kT0{seconds(1000)};

TEST(Debouncer, AThousandFlapsInAMinuteSendFiveAndOneSummaryOf995) {
    // 1000 alerts at t = 0, 60 ms, ..., 59.94 s (i * 60 ms, i = 0..999): the first five
    // (t = 0..240 ms) fill the window, the other 1000 - 5 = 995 are held back. At t = 60 s the
    // alert of t = 0 leaves the window, so the summary of 995 goes then, and not before.
    Debouncer d(5);
    std::size_t sent = 0;
    for (int i = 0; i < 1000; ++i) {
        const auto now = kT0 + milliseconds(60 * i);
        const auto decision = d.admit("s1", i % 2 == 0 ? "suspended" : "resumed", now);
        EXPECT_FALSE(decision.summary) << "at alert " << i;
        sent += decision.send ? 1 : 0;
        EXPECT_TRUE(d.flush(now).empty()) << "at alert " << i;
    }
    EXPECT_EQ(sent, 5U);
    EXPECT_TRUE(d.flush(kT0 + milliseconds(59999)).empty());
    const auto due = d.flush(kT0 + seconds(60));
    ASSERT_EQ(due.size(), 1U);
    EXPECT_EQ(due[0].first, "s1");
    // Of i = 5..999, the even ones are suspended: 6, 8, ..., 998 = 497; the odd 5..999 = 498.
    EXPECT_EQ(due[0].second, (Debouncer::HeldBack{{"resumed", 498}, {"suspended", 497}}));
    EXPECT_TRUE(d.flush(kT0 + seconds(61)).empty()) << "one summary, not one per tick";
}

TEST(Debouncer, TheSummaryGoesBeforeANewerAlertAndAtMostOneAWindow) {
    Debouncer d(2);
    EXPECT_TRUE(d.admit("s", "fault", kT0).send);
    EXPECT_TRUE(d.admit("s", "fault", kT0 + seconds(1)).send);
    EXPECT_FALSE(d.admit("s", "fault", kT0 + seconds(2)).send);  // held: fault 1
    // At 60 s the alert of 0 s leaves; the summary takes its place, the new one finds none.
    const auto at60 = d.admit("s", "broken", kT0 + seconds(60));
    ASSERT_TRUE(at60.summary);
    EXPECT_EQ(*at60.summary, (Debouncer::HeldBack{{"fault", 1}}));
    EXPECT_FALSE(at60.send);  // held: broken 1
    // At 61 s the alert of 1 s leaves: a summary went 1 s ago, so the place goes to a new alert.
    EXPECT_TRUE(d.flush(kT0 + seconds(61)).empty());
    EXPECT_TRUE(d.admit("s", "resumed", kT0 + seconds(61)).send);
    // The window holds 60 s and 61 s until 120 s; then the broken one is summarised.
    EXPECT_TRUE(d.flush(kT0 + milliseconds(119999)).empty());
    const auto due = d.flush(kT0 + seconds(120));
    ASSERT_EQ(due.size(), 1U);
    EXPECT_EQ(due[0].second, (Debouncer::HeldBack{{"broken", 1}}));
}

TEST(Debouncer, SessionsAreLimitedApart) {
    Debouncer d(1);
    EXPECT_TRUE(d.admit("a", "fault", kT0).send);
    EXPECT_TRUE(d.admit("b", "fault", kT0).send);
    EXPECT_FALSE(d.admit("a", "fault", kT0 + seconds(59)).send);
    EXPECT_TRUE(d.admit("b", "fault", kT0 + seconds(60)).send) << "b's own window has room";
}

TEST(Debouncer, NoAlertInAnySixtySecondsPastTheLimitOverTenMinutes) {
    // A link flapping every 10 ms for 10 minutes (60 000 alerts): in every 60 s window of the
    // sent times at most 5, summaries included; every alert is either sent or counted in a
    // summary, none lost.
    Debouncer d(5);
    std::vector<Debouncer::TimePoint> sent;
    std::size_t plain = 0;
    std::size_t held_total = 0;
    const auto summary = [&](Debouncer::TimePoint now, const Debouncer::HeldBack& held) {
        sent.push_back(now);
        held_total += held.at("suspended");
    };
    const int n = 60'000;
    for (int i = 0; i < n; ++i) {
        const auto now = kT0 + milliseconds(10 * i);
        for (const auto& [s, held] : d.flush(now)) {
            summary(now, held);
        }
        const auto r = d.admit("s", "suspended", now);
        if (r.summary) {
            summary(now, *r.summary);
        }
        if (r.send) {
            sent.push_back(now);
            ++plain;
        }
    }
    const auto end = kT0 + seconds(3600);
    for (const auto& [s, held] : d.flush(end)) {
        summary(end, held);
    }
    for (std::size_t i = 0; i < sent.size(); ++i) {
        std::size_t in_window = 0;
        for (std::size_t j = i; j < sent.size() && sent[j] - sent[i] < seconds(60); ++j) {
            ++in_window;
        }
        EXPECT_LE(in_window, 5U) << "the window from sent alert " << i;
    }
    EXPECT_EQ(plain + held_total, static_cast<std::size_t>(n));
    // Minute 1: 5 alerts. Each later minute (k = 1..9) starts with the summary of the one
    // before and 4 alerts: 5 + 9 * 4 = 41 alerts, 10 summaries (the last at the end).
    EXPECT_EQ(plain, 41U);
    EXPECT_EQ(sent.size() - plain, 10U);
}

TEST(Debouncer, ForgetsAnIdleSessionOnly) {
    Debouncer d(1);
    d.admit("s", "finished", kT0);
    d.forget_if_idle("s", kT0 + seconds(59));
    EXPECT_TRUE(d.tracks("s"));
    d.forget_if_idle("s", kT0 + seconds(60));
    EXPECT_FALSE(d.tracks("s"));
}

}  // namespace
}  // namespace gyrocal::alerts
