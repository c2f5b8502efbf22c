#include "gyrocal/api/units.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <numbers>

namespace gyrocal {
namespace {

TEST(Angle, ConvertsBetweenDegreesArcsecondsAndRadians) {
    // 1° = 3600″; 0.5° = 1800″; π rad = 180°.
    EXPECT_DOUBLE_EQ(Angle::degrees(1.0).arcsec(), 3600.0);
    EXPECT_DOUBLE_EQ(Angle::arcseconds(1800.0).deg(), 0.5);
    EXPECT_DOUBLE_EQ(Angle::radians(std::numbers::pi).deg(), 180.0);
    EXPECT_DOUBLE_EQ(Angle::degrees(90.0).rad(), std::numbers::pi / 2.0);
}

TEST(Angle, ArithmeticKeepsTheUnit) {
    // 30° + 36″ = 30.01°; 30.01° − 30° = 36″.
    const Angle a = Angle::degrees(30.0) + Angle::arcseconds(36.0);
    EXPECT_NEAR(a.deg(), 30.01, 1e-12);
    EXPECT_NEAR((a - Angle::degrees(30.0)).arcsec(), 36.0, 1e-9);
    EXPECT_DOUBLE_EQ((Angle::degrees(60.0) / 2.0).deg(), 30.0);
    EXPECT_DOUBLE_EQ(Angle::degrees(90.0) / Angle::degrees(30.0), 3.0);
    EXPECT_LT(Angle::arcseconds(1.0), Angle::degrees(1.0));
}

TEST(AngularRate, ConvertsHoursAndSeconds) {
    // 15 °/h = 15/3600 °/s = 0.0041666… °/s.
    EXPECT_DOUBLE_EQ(AngularRate::deg_per_h(15.0).deg_s(), 15.0 / 3600.0);
    EXPECT_DOUBLE_EQ(AngularRate::deg_per_s(1.0).deg_h(), 3600.0);
    EXPECT_NEAR(AngularRate::rad_per_s(std::numbers::pi).deg_s(), 180.0, 1e-12);
}

TEST(AngularRate, TimesDurationIsAnAngleAndAngleOverRateIsATime) {
    // 60 °/s for 2.5 s = 150°; 360° at 60 °/s = 6 s.
    const Angle turned = AngularRate::deg_per_s(60.0) * std::chrono::milliseconds(2500);
    EXPECT_DOUBLE_EQ(turned.deg(), 150.0);
    EXPECT_DOUBLE_EQ((Angle::degrees(360.0) / AngularRate::deg_per_s(60.0)).count(), 6.0);
}

}  // namespace
}  // namespace gyrocal
