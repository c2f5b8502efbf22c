#include "gyrocal/session/suspenders.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace gyrocal::session {
namespace {

// Every figure below follows from the default limits (clause 6.2): temperature 19–21 °C with
// 0.2 °C hysteresis (clears inside [19.2, 20.8]), drift at most 1 °C/h over 600 s with 0.2 °C/h
// hysteresis (clears at ≤ 0.8 °C/h), humidity 30–75 % with 2 % hysteresis (clears inside
// [32, 73]), settle 300 s.
constexpr double kGoodT = 20.0;
constexpr double kGoodRh = 50.0;

std::vector<Condition> conditions(const std::vector<Tripped>& ts) {
    std::vector<Condition> out;
    for (const auto& t : ts) {
        out.push_back(t.condition);
    }
    return out;
}

bool is_active(const Suspenders& s, Condition c) {
    for (const auto& t : s.active()) {
        if (t.condition == c) {
            return true;
        }
    }
    return false;
}

TEST(SuspendersTemperature, TripsJustAboveTheBandNotOnItsEdge) {
    Suspenders s;
    EXPECT_TRUE(s.observe(0.0, 21.0, kGoodRh).empty());  // on the limit: inside
    EXPECT_FALSE(s.any_active());
    const auto t = s.observe(10.0, 21.01, kGoodRh);
    ASSERT_EQ(conditions(t), std::vector<Condition>{Condition::temperature});
    EXPECT_DOUBLE_EQ(t[0].since_s, 10.0);
    EXPECT_NE(t[0].reason.find("21.01"), std::string::npos) << t[0].reason;
    EXPECT_TRUE(is_active(s, Condition::temperature));
}

TEST(SuspendersTemperature, ClearsOnlyAHysteresisInsideTheBand) {
    Suspenders s;
    s.observe(0.0, 21.01, kGoodRh);
    // 21.0 − 0.2 = 20.8: 21.0 and 20.9 are back in the band but not inside it by 0.2.
    s.observe(10.0, 21.0, kGoodRh);
    EXPECT_TRUE(is_active(s, Condition::temperature));
    s.observe(20.0, 20.9, kGoodRh);
    EXPECT_TRUE(is_active(s, Condition::temperature));
    s.observe(30.0, 20.8, kGoodRh);
    EXPECT_FALSE(s.any_active());
}

TEST(SuspendersTemperature, TheLowSideMirrorsTheHighSide) {
    Suspenders s;
    EXPECT_TRUE(s.observe(0.0, 19.0, kGoodRh).empty());
    EXPECT_EQ(conditions(s.observe(10.0, 18.99, kGoodRh)),
              std::vector<Condition>{Condition::temperature});
    s.observe(20.0, 19.1, kGoodRh);  // 19.0 + 0.2 = 19.2
    EXPECT_TRUE(is_active(s, Condition::temperature));
    s.observe(30.0, 19.2, kGoodRh);
    EXPECT_FALSE(s.any_active());
}

// A linear ramp of `rate_c_h` from 20 °C, read every 10 s from t = 0 to t = end_s; returns
// everything that tripped, with the time it tripped at.
std::vector<Tripped> ramp(Suspenders& s, double rate_c_h, double end_s) {
    std::vector<Tripped> all;
    for (int i = 0; i * 10.0 <= end_s; ++i) {
        const double t = i * 10.0;
        for (auto& x : s.observe(t, kGoodT + rate_c_h * t / 3600.0, kGoodRh)) {
            all.push_back(x);
        }
    }
    return all;
}

TEST(SuspendersDrift, ATwoDegreePerHourRampTripsOnceItSpansTheWindow) {
    // By hand: over the 600 s window the ramp rises 2 °C/h × 600 s / 3600 s/h = 1/3 °C, so
    // |ΔT| / Δt = (1/3 °C) / (1/6 h) = 2.0 °C/h > 1.0 °C/h. The temperature itself stays in
    // the band (20.33 °C at 600 s). Before 600 s the history spans less than a window: no figure.
    Suspenders s;
    EXPECT_TRUE(ramp(s, 2.0, 590.0).empty());
    const auto t = s.observe(600.0, kGoodT + 2.0 * 600.0 / 3600.0, kGoodRh);
    ASSERT_EQ(conditions(t), std::vector<Condition>{Condition::drift});
    EXPECT_DOUBLE_EQ(t[0].since_s, 600.0);
    EXPECT_NE(t[0].reason.find("2.00 degC/h"), std::string::npos) << t[0].reason;
}

TEST(SuspendersDrift, AHalfDegreePerHourRampDoesNotTrip) {
    // (0.5 × 600 / 3600 °C) / (1/6 h) = 0.5 °C/h ≤ 1.0 °C/h, for every window up to 1200 s.
    Suspenders s;
    EXPECT_TRUE(ramp(s, 0.5, 1200.0).empty());
    EXPECT_FALSE(s.any_active());
}

TEST(SuspendersDrift, ClearsOnlyBelowTheLimitLessItsHysteresis) {
    Suspenders s;
    ASSERT_EQ(conditions(ramp(s, 2.0, 600.0)), std::vector<Condition>{Condition::drift});
    // Flat at T(600) = 20 + 1/3 °C from then on. At t > 600 the window's base reading is at
    // t − 600 on the ramp, so drift = (2/3600 × (600 − (t − 600))) °C / (1/6 h)
    //                                = 2 × (1200 − t) / 600 °C/h.
    const double flat = kGoodT + 2.0 * 600.0 / 3600.0;
    for (double t = 610.0; t <= 950.0; t += 10.0) {
        s.observe(t, flat, kGoodRh);
    }
    // t = 950: 2 × 250 / 600 = 0.833 °C/h, under 1.0 but above 0.8: still tripped.
    EXPECT_TRUE(is_active(s, Condition::drift));
    s.observe(960.0, flat, kGoodRh);  // 0.8 exactly: left out (rounding), not asserted
    s.observe(970.0, flat, kGoodRh);  // 2 × 230 / 600 = 0.767 °C/h ≤ 0.8: cleared
    EXPECT_FALSE(is_active(s, Condition::drift));
}

TEST(SuspendersDrift, ResetHistoryForgetsTheRamp) {
    Suspenders s;
    ramp(s, 2.0, 590.0);
    s.reset_history();
    // After the reset the history starts at 600 s: no window yet, however steep the ramp.
    for (double t = 600.0; t < 1200.0; t += 10.0) {
        EXPECT_TRUE(s.observe(t, kGoodT + 2.0 * t / 3600.0, kGoodRh).empty()) << t;
    }
}

TEST(SuspendersHumidity, TripsBelowThirtyAndClearsOnlyAboveThirtyTwo) {
    Suspenders s;
    EXPECT_TRUE(s.observe(0.0, kGoodT, 30.0).empty());
    EXPECT_EQ(conditions(s.observe(10.0, kGoodT, 29.9)),
              std::vector<Condition>{Condition::humidity});
    s.observe(20.0, kGoodT, 31.9);  // 30 + 2 = 32: not yet
    EXPECT_TRUE(is_active(s, Condition::humidity));
    s.observe(30.0, kGoodT, 32.1);
    EXPECT_FALSE(s.any_active());
}

TEST(SuspendersHumidity, TheHighSideTripsAboveSeventyFive) {
    Suspenders s;
    EXPECT_TRUE(s.observe(0.0, kGoodT, 75.0).empty());
    EXPECT_EQ(conditions(s.observe(10.0, kGoodT, 75.1)),
              std::vector<Condition>{Condition::humidity});
    s.observe(20.0, kGoodT, 73.1);  // 75 − 2 = 73
    EXPECT_TRUE(is_active(s, Condition::humidity));
    s.observe(30.0, kGoodT, 72.9);
    EXPECT_FALSE(s.any_active());
}

TEST(SuspendersLink, LostTripsOnceAndRestoredClears) {
    Suspenders s;
    s.link_lost(5.0, "turntable: timeout");
    s.link_lost(6.0, "turntable: timeout again");  // already tripped: no second entry
    ASSERT_EQ(s.active().size(), 1U);
    EXPECT_EQ(s.active()[0].condition, Condition::link);
    EXPECT_EQ(s.active()[0].reason, "turntable: timeout");
    EXPECT_DOUBLE_EQ(s.active()[0].since_s, 5.0);
    // Good readings of the laboratory do not clear a link.
    EXPECT_TRUE(s.observe(10.0, kGoodT, kGoodRh).empty());
    EXPECT_TRUE(s.any_active());
    s.link_restored(20.0);
    EXPECT_FALSE(s.any_active());
}

TEST(SuspendersObserve, ReturnsOnlyConditionsThatNewlyTripped) {
    Suspenders s;
    EXPECT_EQ(conditions(s.observe(0.0, 21.5, kGoodRh)),
              std::vector<Condition>{Condition::temperature});
    // Temperature still out, humidity newly out: only humidity is news.
    EXPECT_EQ(conditions(s.observe(10.0, 21.5, 29.0)), std::vector<Condition>{Condition::humidity});
    EXPECT_TRUE(s.observe(20.0, 21.5, 29.0).empty());
    EXPECT_EQ(s.active().size(), 2U);
    // Both at once are both news.
    Suspenders both;
    EXPECT_EQ(conditions(both.observe(0.0, 18.0, 80.0)),
              (std::vector<Condition>{Condition::temperature, Condition::humidity}));
}

TEST(SuspendersSettle, SettledOnlyAfterSettleTimeWithNothingActive) {
    Suspenders s;
    EXPECT_TRUE(s.settled(0.0));  // nothing has ever failed
    s.observe(100.0, 21.5, kGoodRh);
    EXPECT_FALSE(s.settled(100.0));
    EXPECT_FALSE(s.settled(10000.0));  // active: never settled, however long
    s.observe(400.0, kGoodT, kGoodRh);
    EXPECT_FALSE(s.settled(400.0));
    EXPECT_FALSE(s.settled(699.0));
    EXPECT_TRUE(s.settled(700.0));  // 400 + 300
}

// Issue 24.2: a link is its own cause, with its own short settle (default 1 s), never the
// laboratory's 300 s, and never settled while the link is down.
TEST(SuspendersSettle, ALinkSettlesOnItsOwnShortTime) {
    Suspenders s;
    s.link_lost(100.0, "turntable: link lost");
    EXPECT_TRUE(s.link_down());
    EXPECT_FALSE(s.settled(10000.0));  // down: never settled
    s.link_restored(110.0);
    EXPECT_FALSE(s.link_down());
    EXPECT_FALSE(s.settled(110.9));
    EXPECT_TRUE(s.settled(111.0));  // 110 + 1
}

TEST(SuspendersSettle, TheLinkSettleIsConfigurable) {
    SuspenderLimits l;
    l.link_settle_s = 5.0;
    Suspenders s(l);
    s.link_lost(0.0, "gyro: link lost");
    s.link_restored(10.0);
    EXPECT_FALSE(s.settled(14.9));
    EXPECT_TRUE(s.settled(15.0));
}

TEST(SuspendersSettle, EachCauseKeepsItsOwnSettleWhenBothFailed) {
    Suspenders s;
    s.observe(0.0, 21.5, kGoodRh);  // temperature out
    s.link_lost(10.0, "environment: link lost");
    s.observe(100.0, kGoodT, kGoodRh);  // temperature clears at 100
    s.link_restored(350.0);             // the link at 350
    EXPECT_FALSE(s.settled(350.5));     // 350 + 1 not yet
    EXPECT_TRUE(s.settled(400.0));      // 100 + 300 and 350 + 1 both passed
    Suspenders t;
    t.observe(0.0, 21.5, kGoodRh);
    t.link_lost(10.0, "environment: link lost");
    t.link_restored(20.0);
    t.observe(100.0, kGoodT, kGoodRh);
    EXPECT_FALSE(t.settled(399.0));  // the laboratory's 300 s still runs
    EXPECT_TRUE(t.settled(400.0));
}

TEST(SuspendersSettle, TheSettleTimeCountsFromTheLastConditionToClear) {
    Suspenders s;
    s.observe(0.0, 21.5, 29.0);         // temperature and humidity out
    s.observe(100.0, kGoodT, 29.0);     // temperature clears at 100
    EXPECT_FALSE(s.settled(450.0));     // humidity still out
    s.observe(200.0, kGoodT, kGoodRh);  // humidity clears at 200
    EXPECT_FALSE(s.settled(499.0));
    EXPECT_TRUE(s.settled(500.0));  // 200 + 300, not 100 + 300
}

TEST(SuspendersNames, ConditionsHaveTheirNames) {
    EXPECT_EQ(to_string(Condition::temperature), "temperature");
    EXPECT_EQ(to_string(Condition::drift), "drift");
    EXPECT_EQ(to_string(Condition::humidity), "humidity");
    EXPECT_EQ(to_string(Condition::link), "link");
}

}  // namespace
}  // namespace gyrocal::session
