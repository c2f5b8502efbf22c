// Unit tests for gyrocal/metrology/consistency.hpp: 7.6 rate consistency Cv and 7.7 pointing
// consistency Cg, both variants of SPEC's Decision.

#include "gyrocal/metrology/consistency.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gyrocal/api/units.hpp"

namespace {

using gyrocal::Angle;
using gyrocal::metrology::consistency;
using gyrocal::metrology::ConsistencySet;
using gyrocal::metrology::ConsistencyVariant;

// Readings such as 180.054° are not exact in binary (error ≤ 2.8e-14°); a difference of two
// carries ≤ 6e-14°, which over ≥ 90° and × 100 is ≤ 7e-14 %. 1e-9 % is safe and 1e5 times
// smaller than the 1e-4 % resolution of the figures below.
constexpr double kTol = 1e-9;

ConsistencySet set(std::string condition, std::vector<std::pair<double, double>> nominal_gyro) {
    ConsistencySet s{std::move(condition), {}};
    for (const auto& [nominal, gyro] : nominal_gyro) {
        s.readings.push_back({Angle::degrees(nominal), Angle::degrees(gyro)});
    }
    return s;
}

// Reference 60 °/s reads the nominal angles exactly; two other rates differ by round percents.
//               90°       180°       360°
//   60 deg/s    90.000    180.000    360.000   (reference)
//   1 deg/s     90.018    179.982    360.036
//   300 deg/s   89.991    180.054    359.928
ConsistencySet reference_60() {
    return set("60 deg/s", {{90.0, 90.0}, {180.0, 180.0}, {360.0, 360.0}});
}
std::vector<ConsistencySet> other_rates() {
    return {set("1 deg/s", {{90.0, 90.018}, {180.0, 179.982}, {360.0, 360.036}}),
            set("300 deg/s", {{90.0, 89.991}, {180.0, 180.054}, {360.0, 359.928}})};
}

TEST(Consistency, FromReferenceIsLargestRelativeChange) {
    // 7.6 Decision: Cv = max_v,i |M_v,i − M_60,i| / |M_60,i| × 100 %.
    //   1 deg/s:   0.018/90 = 0.0002 → 0.02 %;  0.018/180 → 0.01 %;  0.036/360 → 0.01 %
    //   300 deg/s: 0.009/90 = 0.0001 → 0.01 %;  0.054/180 = 0.0003 → 0.03 %;  0.072/360 → 0.02 %
    // max = 0.03 % at 300 deg/s, 180°.
    const auto others = other_rates();
    const auto result = consistency(reference_60(), others);
    EXPECT_NEAR(result.from_reference_percent, 0.03, kTol);
    EXPECT_EQ(result.worst_condition, "300 deg/s");
    EXPECT_NEAR(result.worst_point.deg(), 180.0, 1e-9);
    EXPECT_NEAR(result.value(ConsistencyVariant::from_reference), 0.03, kTol);
}

TEST(Consistency, EveryComparedChangeIsKeptForThePlot) {
    // Issue 23.1: the certificate's Cv/Cg plot draws these, so they are the table above worked
    // by hand, by condition in the order given and by point: 0.02, 0.01, 0.01 % at 1 deg/s and
    // 0.01, 0.03, 0.02 % at 300 deg/s.
    const auto others = other_rates();
    const auto result = consistency(reference_60(), others);
    const struct {
        const char* condition;
        double point_deg;
        double percent;
    } expected[] = {{"1 deg/s", 90.0, 0.02},    {"1 deg/s", 180.0, 0.01},
                    {"1 deg/s", 360.0, 0.01},   {"300 deg/s", 90.0, 0.01},
                    {"300 deg/s", 180.0, 0.03}, {"300 deg/s", 360.0, 0.02}};
    ASSERT_EQ(result.changes.size(), std::size(expected));
    for (std::size_t i = 0; i < std::size(expected); ++i) {
        EXPECT_EQ(result.changes[i].condition, expected[i].condition) << i;
        EXPECT_NEAR(result.changes[i].nominal.deg(), expected[i].point_deg, 1e-12) << i;
        EXPECT_NEAR(result.changes[i].percent, expected[i].percent, kTol) << i;
    }
}

TEST(Consistency, RangeAcrossConditionsOverReference) {
    // 7.6 alternative: max_i (max_v M_v,i − min_v M_v,i) / |M_60,i| × 100 %, reference included:
    //   90°:  max 90.018, min 89.991   → 0.027/90  = 0.0003 → 0.03 %
    //   180°: max 180.054, min 179.982 → 0.072/180 = 0.0004 → 0.04 %
    //   360°: max 360.036, min 359.928 → 0.108/360 = 0.0003 → 0.03 %
    // max = 0.04 %.
    const auto others = other_rates();
    const auto result = consistency(reference_60(), others);
    EXPECT_NEAR(result.range_percent, 0.04, kTol);
    EXPECT_NEAR(result.value(ConsistencyVariant::range), 0.04, kTol);
}

TEST(Consistency, RangeIncludesTheReference) {
    // 7.6 alternative, "the conditions c including the reference": at 180° the reference reads
    // 180.000 and both others read above it, 180.018 and 180.036.
    //   range with reference: 180.036 − 180.000 = 0.036 → 0.036/180 × 100 = 0.02 %
    //   without it:           180.036 − 180.018 = 0.018 → 0.01 %
    // from-reference: max(0.018, 0.036)/180 × 100 = 0.02 % at "300 deg/s".
    const auto reference = set("60 deg/s", {{180.0, 180.0}});
    const std::vector<ConsistencySet> others{set("1 deg/s", {{180.0, 180.018}}),
                                             set("300 deg/s", {{180.0, 180.036}})};
    const auto result = consistency(reference, others);
    EXPECT_NEAR(result.range_percent, 0.02, kTol);
    EXPECT_NEAR(result.from_reference_percent, 0.02, kTol);
    EXPECT_EQ(result.worst_condition, "300 deg/s");
}

TEST(Consistency, PointsMatchedByNominalNotByPosition) {
    // Readings of the other set listed in a different order (360° first) and omitting 180°
    // ("Sets may omit reference points"):
    //   360°: |360.072 − 360| / 360 = 0.0002 → 0.02 %;  90°: |90.009 − 90| / 90 → 0.01 %.
    // from-reference 0.02 % at 360°. Matching by index would compare 360.072 with 90 (≈ 300 %).
    // Range: 360° → 0.072/360 → 0.02 %; 90° → 0.009/90 → 0.01 %; 180° has only the reference
    // (range 0). max 0.02 %.
    const std::vector<ConsistencySet> others{set("east", {{360.0, 360.072}, {90.0, 90.009}})};
    const auto result =
        consistency(set("up", {{90.0, 90.0}, {180.0, 180.0}, {360.0, 360.0}}), others);
    EXPECT_NEAR(result.from_reference_percent, 0.02, kTol);
    EXPECT_NEAR(result.worst_point.deg(), 360.0, 1e-9);
    EXPECT_EQ(result.worst_condition, "east");
    EXPECT_NEAR(result.range_percent, 0.02, kTol);
}

TEST(Consistency, PointingVariantWithUpReference) {
    // 7.7 Decision: Cg = max_g,i |M_g,i − M_up,i| / |M_up,i| × 100 %, reference "up". The
    // reference itself is off its nominal: 90° reads 90.009, 270° reads 269.973.
    //   north: 90.0315 → |90.0315 − 90.009| = 0.0225 / 90.009 × 100 = 0.024998 %
    //          270.000 → 0.027 / 269.973 × 100 = 0.010001 %
    //   east:  89.991  → 0.018 / 90.009 × 100 = 0.019998 %
    //          269.946 → 0.027 / 269.973 × 100 = 0.010001 %
    // max: north, 90°: 0.0225/90.009 × 100 = 2.25/90.009 %; since 90.009 × 0.025 = 2.250225,
    // 2.25/90.009 = 0.025 × 2.25/2.250225 = 0.025 × 0.99990001 = 0.02499750 %.
    // Range (with up): 90°: 90.0315 − 89.991 = 0.0405 / 90.009 × 100 = 0.0449955 %;
    //   270°: 270.000 − 269.946 = 0.054 / 269.973 × 100 = 0.0200020 %. max 0.0449955 %
    //   (0.0405/90.009 = 0.045 × 90/90.009 = 0.045 × 0.99990001 = 0.04499550).
    const auto reference = set("up", {{90.0, 90.009}, {270.0, 269.973}});
    const std::vector<ConsistencySet> others{set("north", {{90.0, 90.0315}, {270.0, 270.0}}),
                                             set("east", {{90.0, 89.991}, {270.0, 269.946}})};
    const auto result = consistency(reference, others);
    EXPECT_NEAR(result.from_reference_percent, 0.0249975, 1e-7);
    EXPECT_EQ(result.worst_condition, "north");
    EXPECT_NEAR(result.worst_point.deg(), 90.0, 1e-9);
    EXPECT_NEAR(result.range_percent, 0.0449955, 1e-7);
}

TEST(Consistency, DenominatorIsMagnitudeOfReference) {
    // 7.6: |M_ref,i| in the denominator. A point at −90° reading −90.000 (reference) and
    // −89.982 (other): |−89.982 − (−90)| / |−90| × 100 = 0.018/90 × 100 = 0.02 %, positive.
    // Range: (−89.982 − (−90.000)) / 90 × 100 = 0.02 % as well.
    const std::vector<ConsistencySet> others{set("10 deg/s", {{-90.0, -89.982}})};
    const auto result = consistency(set("60 deg/s", {{-90.0, -90.0}}), others);
    EXPECT_NEAR(result.from_reference_percent, 0.02, kTol);
    EXPECT_NEAR(result.range_percent, 0.02, kTol);
}

TEST(Consistency, NominalMatchToleranceIsTightButAbsorbsNoise) {
    // Points match within 1e-9°. 90° + 1e-12° matches the reference 90° (|Δ| 1e-12 < 1e-9);
    // |90.018 − 90| / 90 × 100 = 0.02 %.
    const std::vector<ConsistencySet> close{set("1 deg/s", {{90.0 + 1e-12, 90.018}})};
    EXPECT_NEAR(consistency(set("60 deg/s", {{90.0, 90.0}}), close).from_reference_percent, 0.02,
                kTol);
    // 90° + 1e-6° (≈ 3.6 mas) is another point, absent from the reference: precondition broken.
    const std::vector<ConsistencySet> far{set("1 deg/s", {{90.0 + 1e-6, 90.018}})};
    EXPECT_THROW(static_cast<void>(consistency(set("60 deg/s", {{90.0, 90.0}}), far)),
                 std::invalid_argument);
}

TEST(Consistency, PointMissingFromReferenceThrows) {
    // 7.6 precondition: every reading of another set has a reference reading at its point.
    const std::vector<ConsistencySet> others{
        set("1 deg/s", {{90.0, 90.018}, {120.0, 120.012}})};  // 120° not in the reference
    EXPECT_THROW(static_cast<void>(consistency(reference_60(), others)), std::invalid_argument);
}

TEST(Consistency, ZeroReferenceReadingThrows) {
    // 7.6 precondition: |M_ref,i| = 0 at a compared point leaves the ratio undefined.
    const std::vector<ConsistencySet> others{set("1 deg/s", {{30.0, 30.006}})};
    EXPECT_THROW(static_cast<void>(consistency(set("60 deg/s", {{30.0, 0.0}}), others)),
                 std::invalid_argument);
}

TEST(Consistency, ZeroReferenceAtUncomparedPointIsAllowed) {
    // Only compared points need a non-zero reference: the reference's 0° point reads 0 but no
    // other set has 0°. At 90°: |90.018 − 90|/90 × 100 = 0.02 % for both variants.
    const std::vector<ConsistencySet> others{set("1 deg/s", {{90.0, 90.018}})};
    const auto result = consistency(set("60 deg/s", {{0.0, 0.0}, {90.0, 90.0}}), others);
    EXPECT_NEAR(result.from_reference_percent, 0.02, kTol);
    EXPECT_NEAR(result.range_percent, 0.02, kTol);
}

TEST(Consistency, EmptyReferenceThrows) {
    const std::vector<ConsistencySet> others{set("1 deg/s", {{90.0, 90.018}})};
    EXPECT_THROW(static_cast<void>(consistency(set("60 deg/s", {}), others)),
                 std::invalid_argument);
}

}  // namespace
