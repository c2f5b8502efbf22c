#include "gyrocal/sim/turntable_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace gyrocal::sim {
namespace {

TurntableParams exact_table() {
    TurntableParams p;
    p.accel_deg_s2 = 120.0;
    p.positioning_error_arcsec = 0.0;
    p.rate_error = 0.0;
    return p;
}

TEST(TurntableModel, TrapezoidalMoveTimeMatchesTheClosedForm) {
    // 0→360° at 60 °/s, a = 120 °/s²: accelerating takes v/a = 0.5 s over v²/2a = 15°, the
    // same to brake, leaving 330° of cruise at 60 °/s = 5.5 s: 6.5 s in all (7.1 allows 8 s).
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.move_to(0.0, 360.0, 60.0).ok());
    EXPECT_NEAR(table.motion_end(), 6.5, 1e-12);
    // Half-way through the ramp: θ = a·t²/2 = 120·0.25²/2 = 3.75°, ω = 30 °/s.
    EXPECT_NEAR(table.true_angle(0.25), 3.75, 1e-12);
    EXPECT_NEAR(table.rate(0.25), 30.0, 1e-12);
    // Cruising at 3 s: 15° + 60·2.5 = 165°.
    EXPECT_NEAR(table.true_angle(3.0), 165.0, 1e-12);
    EXPECT_NEAR(table.rate(3.0), 60.0, 1e-12);
    EXPECT_TRUE(table.status(6.4).moving);
    EXPECT_FALSE(table.status(6.5).moving);
    EXPECT_TRUE(table.status(6.5).in_position);
    EXPECT_NEAR(table.position(7.0), 360.0, 1e-12);
    EXPECT_EQ(table.rate(7.0), 0.0);
}

TEST(TurntableModel, ShortMoveHasATriangularProfile) {
    // 10° at 60 °/s with a = 120 °/s² never reaches 60 °/s (that needs 2·15° = 30°):
    // peak √(10·120) = 34.641 °/s at t = √(10/120) = 0.288675 s, done at 0.577350 s.
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.move_to(0.0, 10.0, 60.0).ok());
    EXPECT_NEAR(table.motion_end(), 2.0 * std::sqrt(10.0 / 120.0), 1e-12);
    EXPECT_NEAR(table.rate(std::sqrt(10.0 / 120.0)), std::sqrt(1200.0), 1e-9);
    EXPECT_NEAR(table.position(1.0), 10.0, 1e-12);
}

TEST(TurntableModel, PositioningErrorStaysWithinItsBoundOverManyMoves) {
    // Clause 6.1: ±0.1″. The sim draws each stop uniformly within ±0.08″; the encoder reads
    // the target, the table lands δ off it.
    TurntableParams p = exact_table();
    p.positioning_error_arcsec = 0.08;
    TurntableModel table(p, 42);
    double t = 0.0;
    double worst = 0.0;
    for (int i = 1; i <= 500; ++i) {
        const double target = (i % 12 + 1) * 30.0 * (i % 2 ? 1 : -1);
        ASSERT_TRUE(table.move_to(t, target, 300.0).ok());
        t = table.motion_end() + 0.1;
        EXPECT_NEAR(table.position(t), target, 1e-9);  // the encoder says "there"
        const double error_arcsec = (table.true_angle(t) - target) * 3600.0;
        EXPECT_LE(std::abs(error_arcsec), 0.08 + 1e-6);
        worst = std::max(worst, std::abs(error_arcsec));
    }
    // 500 uniform draws on ±0.08″ all staying under 0.07″ has probability 0.875⁵⁰⁰ ≈ 1e-29.
    EXPECT_GT(worst, 0.07);
}

TEST(TurntableModel, ZeroMakesThePositionReadZero) {
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.move_to(0.0, 123.0, 60.0).ok());
    const double t = table.motion_end() + 1.0;
    ASSERT_TRUE(table.zero(t).ok());
    EXPECT_NEAR(table.position(t), 0.0, 1e-12);
    ASSERT_TRUE(table.move_to(t, 30.0, 60.0).ok());
    EXPECT_NEAR(table.true_angle(table.motion_end() + 1.0), 153.0, 1e-12);
}

TEST(TurntableModel, RefusesMotionWhileMovingOrBeyondItsRate) {
    TurntableModel table(exact_table(), 1);
    // docs/protocols.md "Protocols": a parameter no state makes acceptable is invalid_argument
    // (result 5).
    EXPECT_EQ(table.move_to(0.0, 30.0, 301.0).error().code, Errc::invalid_argument);
    EXPECT_EQ(table.move_to(0.0, 30.0, 0.0).error().code, Errc::invalid_argument);
    EXPECT_EQ(table.move_by(0.0, std::nan(""), 60.0).error().code, Errc::invalid_argument);
    EXPECT_EQ(table.spin(0.0, -301.0).error().code, Errc::invalid_argument);
    ASSERT_TRUE(table.move_to(0.0, 30.0, 60.0).ok());
    EXPECT_EQ(table.move_to(0.1, 60.0, 60.0).error().code, Errc::invalid_state);
    EXPECT_EQ(table.zero(0.1).error().code, Errc::invalid_state);
    // Parameters are checked before the state: moving, a bad rate is still invalid_argument.
    EXPECT_EQ(table.move_to(0.1, 60.0, -1.0).error().code, Errc::invalid_argument);
}

// The local key: everything but a stop and the e-stop is invalid_state; ready drops.
TEST(TurntableModel, UnderTheLocalPanelOnlyAStopAndTheEstopAreTaken) {
    TurntableModel table(exact_table(), 1);
    table.set_remote(false);
    EXPECT_FALSE(table.status(0.0).remote);
    EXPECT_FALSE(table.status(0.0).ready);
    EXPECT_TRUE(table.status(0.0).in_position);
    EXPECT_EQ(table.move_to(0.0, 30.0, 60.0).error().code, Errc::invalid_state);
    EXPECT_EQ(table.spin(0.0, 10.0).error().code, Errc::invalid_state);
    EXPECT_EQ(table.zero(0.0).error().code, Errc::invalid_state);
    EXPECT_EQ(table.clear_fault(0.0).error().code, Errc::invalid_state);
    EXPECT_EQ(table.set_pointing(0.0, Pointing::north).error().code, Errc::invalid_state);
    EXPECT_TRUE(table.stop(0.0).ok());
    table.emergency_stop(0.0);
    EXPECT_TRUE(table.status(0.0).estop);
}

TEST(TurntableModel, ControlledStopDeceleratesAtTheLimit) {
    // Spinning at 60 °/s, a stop at t = 1 s brakes for 60/120 = 0.5 s over 60²/240 = 15°.
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.spin(0.0, 60.0).ok());
    EXPECT_TRUE(std::isinf(table.motion_end()));
    const double theta1 = table.true_angle(1.0);  // 15° of ramp + 60·0.5 = 45°
    EXPECT_NEAR(theta1, 45.0, 1e-12);
    ASSERT_TRUE(table.stop(1.0).ok());
    EXPECT_NEAR(table.motion_end(), 1.5, 1e-12);
    EXPECT_NEAR(table.true_angle(2.0), 60.0, 1e-12);
}

TEST(TurntableModel, EmergencyStopLatchesUntilClearedAndTheButtonIsReleased) {
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.move_to(0.0, 360.0, 60.0).ok());
    table.press_estop(1.0);
    // Braking at 1200 °/s² from 60 °/s takes 0.05 s.
    EXPECT_NEAR(table.motion_end(), 1.05, 1e-12);
    const TurntableStatus s = table.status(2.0);
    EXPECT_TRUE(s.estop);
    EXPECT_TRUE(s.fault);
    EXPECT_EQ(s.fault_code, kFaultEstop);
    EXPECT_FALSE(s.ready);
    EXPECT_EQ(table.move_to(2.0, 0.0, 60.0).error().code, Errc::fault);
    EXPECT_EQ(table.clear_fault(2.0).error().code, Errc::fault);  // button still held
    table.release_estop();
    ASSERT_TRUE(table.clear_fault(2.0).ok());
    EXPECT_TRUE(table.status(2.0).ready);
    EXPECT_TRUE(table.move_to(2.0, 0.0, 60.0).ok());
}

TEST(TurntableModel, StallKeepsMovingThenFaults) {
    TurntableModel table(exact_table(), 1);
    ASSERT_TRUE(table.move_to(0.0, 360.0, 60.0).ok());
    table.inject_stall(2.0);
    const double stuck = table.true_angle(2.0);
    EXPECT_EQ(table.true_angle(5.0), stuck);
    EXPECT_TRUE(table.status(3.0).moving);  // the controller still thinks it is moving
    EXPECT_FALSE(table.status(3.0).in_position);
    // Two seconds after the stall the controller raises a following-error fault.
    EXPECT_TRUE(table.status(4.5).fault);
    EXPECT_EQ(table.status(4.5).fault_code, kFaultFollowing);
}

TEST(TurntableModel, DriveFaultAndShortOfPosition) {
    TurntableModel table(exact_table(), 1);
    table.inject_short_of_position(5.0);
    ASSERT_TRUE(table.move_to(0.0, 90.0, 60.0).ok());
    const double t = table.motion_end() + 0.5;
    EXPECT_FALSE(table.status(t).moving);
    EXPECT_FALSE(table.status(t).in_position);  // 5″ short, window 0.5″
    EXPECT_NEAR((90.0 - table.position(t)) * 3600.0, 5.0, 1e-6);
    table.inject_drive_fault(t);
    EXPECT_EQ(table.status(t).fault_code, kFaultDrive);
    EXPECT_EQ(table.move_to(t, 0.0, 60.0).error().code, Errc::fault);
}

TEST(TurntableModel, RepointingTakesItsTimeAndNeedsAMotorisedAxis) {
    TurntableParams p = exact_table();
    p.pointing_time_s = 20.0;
    TurntableModel table(p, 1);
    ASSERT_TRUE(table.set_pointing(0.0, Pointing::north).ok());
    EXPECT_TRUE(table.status(10.0).pointing_busy);
    // docs/protocols.md: neither ready nor in position while re-pointing; both again once it ends.
    EXPECT_FALSE(table.status(10.0).ready);
    EXPECT_FALSE(table.status(10.0).in_position);
    EXPECT_TRUE(table.status(20.0).ready);
    EXPECT_TRUE(table.status(20.0).in_position);
    EXPECT_EQ(table.pointing(10.0), Pointing::up);
    EXPECT_EQ(table.pointing(20.0), Pointing::north);
    EXPECT_EQ(table.move_to(10.0, 30.0, 60.0).error().code, Errc::invalid_state);
    p.motorised_pointing = false;
    TurntableModel manual(p, 1);
    EXPECT_EQ(manual.set_pointing(0.0, Pointing::east).error().code, Errc::not_supported);
}

TEST(TurntableStatus, BitsFollowTheRegisterMap) {
    TurntableStatus s;
    s.ready = true;
    s.moving = false;
    s.in_position = true;
    s.fault = false;
    s.estop = false;
    s.remote = true;
    s.pointing_busy = false;
    // bit 0 ready (1) + bit 2 in position (4) + bit 5 remote (32) = 37
    EXPECT_EQ(s.bits(), 37);
}

}  // namespace
}  // namespace gyrocal::sim
