// The grouping of raw readings into the clause 7 items (SPEC "Which readings feed which item")
// on small data sets whose results are worked by hand in the comments.

#include "gyrocal/analysis/analyze.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace gyrocal::analysis {
namespace {

using ::testing::HasSubstr;

const std::string kHeader =
    "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n";

AnalysisResult analyze_text(const std::string& rows, const StationInputs& station = {},
                            const AnalysisOptions& options = {}) {
    return analyze(parse_raw_csv(kHeader + rows, "s.csv"), station, options);
}

std::string error_of(const std::string& rows, const StationInputs& station = {}) {
    try {
        analyze_text(rows, station);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected an InputError";
    return {};
}

bool has_flag(const AnalysisResult& r, const std::string& code) {
    for (const auto& f : r.flags) {
        if (f.code == code) {
            return true;
        }
    }
    return false;
}

// Three K runs with K₁ = 2770, K₂ = 2769, K₃ = 2771 counts/°:
// C₁ = 60·2770 = 166200, C₂ = 120·2769 = 332280, C₃ = 180·2771 = 498780.
const std::string kKRows =
    "K,1,60,up,60,3,60,166200,\n"
    "K,1,60,up,120,4,120,332280,\n"
    "K,1,60,up,180,5,180,498780,\n";

TEST(Analyze, ScaleFactorAndLinearity) {
    const AnalysisResult r = analyze_text(kKRows);
    ASSERT_TRUE(r.k.has_value());
    // 7.1: K = (2770 + 2769 + 2771)/3 = 2770.
    EXPECT_NEAR(r.k->result.k, 2770.0, 1e-9);
    ASSERT_EQ(r.k->result.k_i.size(), 3U);
    EXPECT_NEAR(r.k->result.k_i[1], 2769.0, 1e-9);
    // 7.2: Kl = (2771 − 2769)/2770 × 100 = 0.0722022 %.
    ASSERT_TRUE(r.k->result.linearity_percent.has_value());
    EXPECT_NEAR(*r.k->result.linearity_percent, 200.0 / 2770.0, 1e-9);
    // LSQ of C on θ: x̄ = 120, ȳ = 997260/3 = 332420; Sxx = 2·60² = 7200;
    // Sxy = (−60)(−166220) + 60·166360 = 19954800 → slope 2771.5, intercept 332420 − 332580.
    ASSERT_TRUE(r.k->result.lsq.has_value());
    EXPECT_NEAR(r.k->result.lsq->slope, 2771.5, 1e-9);
    EXPECT_NEAR(r.k->result.lsq->intercept, -160.0, 1e-6);
    // No latitude given: the counts are not corrected, and the result says so.
    EXPECT_FALSE(r.k->result.earth_rate_corrected);
    EXPECT_TRUE(has_flag(r, "k_earth_rate"));
    // u(Kᵢ) from the count resolution (issue 11.7): u(C) = 1/√6 = 0.408248 count, so at 60°
    // u(K₁) = 0.408248/60 = 6.80414e-3 counts/°; u(K) = √(Σu(Kᵢ)²)/3 with 60°, 120°, 180°:
    // 0.408248·√(2.77778e-4 + 6.94444e-5 + 3.08642e-5)/3 = 0.408248 × 0.0194444/3 = 2.64605e-3.
    ASSERT_EQ(r.k->result.u_k_i.size(), 3U);
    EXPECT_NEAR(r.k->result.u_k_i[0], 6.80414e-3, 1e-8);
    EXPECT_NEAR(r.k->result.u_k, 2.64605e-3, 1e-8);
    // Three runs, where 7.1 asks for six.
    EXPECT_TRUE(has_flag(r, "k_runs"));
    EXPECT_FALSE(r.bs || r.e || r.r || r.cv || r.cg || r.uncertainty);
}

TEST(Analyze, ScaleFactorIsCorrectedForTheEarthRateAtTheSiteLatitude) {
    // At 30° N an upright axis sees Ωe·sin 30° = 15.04107/2 = 7.520535 °/h = 0.00208904 °/s;
    // over t = 10 s that is 0.0208904°. A gyro with K = 2770 counts/° in inertial space counts
    // 2770 · 360.0208904 = 997257.87 → 997258 over a 360° run read 10 s after its zero.
    StationInputs station;
    station.latitude_deg = 30.0;
    const AnalysisResult r = analyze_text("K,1,60,up,360,10,360,997258,\n", station);
    ASSERT_TRUE(r.k.has_value());
    EXPECT_TRUE(r.k->result.earth_rate_corrected);
    ASSERT_TRUE(r.k->earth_rate_deg_h.has_value());
    EXPECT_NEAR(*r.k->earth_rate_deg_h, 7.520535, 1e-5);
    // 997258 / 360.0208904 = 2770.00037 (the 0.13-count rounding is 0.0004 counts/°).
    EXPECT_NEAR(r.k->result.k, 2770.0, 1e-3);
    // Uncorrected it would be 997258/360 = 2770.161, 58 ppm high.
    const AnalysisResult plain = analyze_text("K,1,60,up,360,10,360,997258,\n");
    EXPECT_NEAR(plain.k->result.k, 2770.1611, 1e-3);
    EXPECT_FALSE(r.k->result.linearity_percent.has_value());  // one run: no Kl
}

TEST(Analyze, TheEarthRateCorrectionFollowsTheStationsTwoKeys) {
    // Issue 11.5. A left-handed table: a positive angle turns against the Earth's rotation, so
    // the inertial angle is 360° − 0.0208904° and the same count gives 997258 / 359.9791096
    // = 2770.32. Counts the instrument has compensated: no correction, 997258/360 = 2770.1611.
    StationInputs station;
    station.latitude_deg = 30.0;
    station.table_right_handed = false;
    const AnalysisResult left = analyze_text("K,1,60,up,360,10,360,997258,\n", station);
    ASSERT_TRUE(left.k && left.k->earth_rate_deg_h);
    EXPECT_NEAR(*left.k->earth_rate_deg_h, -7.520535, 1e-5);
    EXPECT_NEAR(left.k->result.k, 997258.0 / (360.0 - 0.0208904), 1e-3);
    station.table_right_handed = true;
    station.counts_earth_compensated = true;
    const AnalysisResult compensated = analyze_text("K,1,60,up,360,10,360,997258,\n", station);
    ASSERT_TRUE(compensated.k.has_value());
    EXPECT_FALSE(compensated.k->result.earth_rate_corrected);
    EXPECT_NEAR(compensated.k->result.k, 2770.1611, 1e-3);
}

TEST(Analyze, EarthRateCorrectionNeedsTheReadTime) {
    StationInputs station;
    station.latitude_deg = 40.0;
    // "K,1,60,up,360," is 14 characters: the empty t_s cell is at column 15.
    EXPECT_THAT(error_of("K,1,60,up,360,,360,997258,\n", station),
                HasSubstr("s.csv:2:15: t_s: the station gives site.latitude_deg"));
}

TEST(Analyze, ZeroStability) {
    // M = 0.001°, 0.003°, 0.002° at 0, 300, 600 s: mean 0.002°, deviations −0.001, +0.001, 0,
    // s = √(2·10⁻⁶/2) = 0.001°; T = 600 s = 1/6 h → Bs = 0.006 °/h; range 0.002° → 0.012 °/h.
    const AnalysisResult r = analyze_text(
        "Bs,,,,,0,,,0.001\n"
        "Bs,,,,,300,,,0.003\n"
        "Bs,,,,,600,,,0.002\n");
    ASSERT_TRUE(r.bs.has_value());
    EXPECT_NEAR(r.bs->bs.deg_h(), 0.006, 1e-12);
    EXPECT_NEAR(r.bs->range_based.deg_h(), 0.012, 1e-12);
    EXPECT_NEAR(r.bs->span_h, 1.0 / 6.0, 1e-12);
    EXPECT_TRUE(has_flag(r, "bs_readings"));  // 3 readings where 7.3 asks for 15
    EXPECT_FALSE(r.k.has_value());
    // Issue 23.4: u(Bs) = Bs/√(2·2) = 0.003 °/h (ν = 2); no K, so no resolution term.
    ASSERT_TRUE(r.bs->u_bs.has_value());
    EXPECT_NEAR(r.bs->u_bs->u, 0.003, 1e-12);
    EXPECT_NEAR(r.bs->u_bs->nu_eff, 2.0, 1e-9);
    EXPECT_NE(r.bs->u_bs->model.find("no K"), std::string::npos);
}

TEST(Analyze, KlAndBsCarryTheirUncertainty) {
    // Issue 23.4, with kKRows (K₁ = 2770 at 60°, K₂ = 2769 at 120°, K₃ = 2771 at 180°, K = 2770,
    // Kl = 200/2770 %) and the Bs readings above.
    // u(Kᵢ)² = (0.408248/θᵢ)² + (Kᵢ·u_θ/θᵢ)², u_θ = 0.10″/3600/√3 = 1.6037507e-5° (the default
    // MPE); ∂Kl/∂K_max = (100 − Kl/3)/K, ∂Kl/∂K_min = (−100 − Kl/3)/K, the third −Kl/(3K).
    const AnalysisResult r = analyze_text(kKRows +
                                          "Bs,,,,,0,,,0.001\n"
                                          "Bs,,,,,300,,,0.003\n"
                                          "Bs,,,,,600,,,0.002\n");
    ASSERT_TRUE(r.k && r.k->result.u_linearity);
    const double u_theta = 0.10 / 3600.0 / std::sqrt(3.0);
    const auto u_k = [&](double k, double theta) {
        return std::hypot(0.40824829 / theta, k * u_theta / theta);
    };
    const double kl = 200.0 / 2770.0;
    const double u_kl = std::sqrt(std::pow((-100.0 - kl / 3.0) / 2770.0 * u_k(2769, 120), 2) +
                                  std::pow((100.0 - kl / 3.0) / 2770.0 * u_k(2771, 180), 2) +
                                  std::pow(-kl / 3.0 / 2770.0 * u_k(2770, 60), 2));
    EXPECT_NEAR(r.k->result.u_linearity->u, u_kl, 1e-9);
    EXPECT_NEAR(r.k->result.u_linearity->expanded, 2.0 * u_kl, 1e-9);
    // Bs with K known: the resolution 1/2770° adds (1/2770)/√12/(1/6 h) = 6.25283e-4 °/h.
    ASSERT_TRUE(r.bs && r.bs->u_bs);
    EXPECT_NEAR(r.bs->u_bs->u, std::hypot(0.003, 6.0 / 2770.0 / std::sqrt(12.0)), 1e-12);
}

TEST(Analyze, ZeroStabilityNeedsTwoReadingsAtDifferentTimes) {
    EXPECT_THAT(error_of("Bs,,,,,0,,,0.001\n"),
                HasSubstr("s.csv:2:1: item: 7.3 needs at least two"));
    EXPECT_THAT(error_of("Bs,,,,,5,,,0.001\nBs,,,,,5,,,0.002\n"), HasSubstr("T = 0"));
}

// Reference sequence (60 °/s, up), three repeats at 30°, 60°, 90°, with deviations chosen to
// be whole multiples of 0.36″ = 0.0001° so the CSV holds them exactly:
//   repeat 1: E = +0.36″, −1.08″, +0.72″   (M = 30.0001, 59.9997, 90.0002)
//   repeat 2: E = +0.72″, −0.72″, +0.72″   (M = 30.0002, 59.9998, 90.0002)
//   repeat 3: E =  0.00″, −1.80″, +0.72″   (M = 30.0000, 59.9995, 90.0002)
const std::string kRefRows =
    "E,1,60,up,30,4.5,30,,30.0001\n"
    "E,1,60,up,60,5,60,,59.9997\n"
    "E,1,60,up,90,5.5,90,,90.0002\n"
    "E,2,60,up,30,4.5,30,,30.0002\n"
    "E,2,60,up,60,5,60,,59.9998\n"
    "E,2,60,up,90,5.5,90,,90.0002\n"
    "E,3,60,up,30,4.5,30,,30.0000\n"
    "E,3,60,up,60,5,60,,59.9995\n"
    "E,3,60,up,90,5.5,90,,90.0002\n";

TEST(Analyze, DeviationFromTheFirstRepeatAndRepeatabilityFromAll) {
    const AnalysisResult r = analyze_text(kRefRows);
    ASSERT_TRUE(r.e.has_value());
    // 7.4 on repeat 1: E = ± max(0.36, 1.08, 0.72) = ±1.08″, the extreme negative.
    EXPECT_NEAR(r.e->result.e.arcsec(), 1.08, 1e-6);
    EXPECT_NEAR(r.e->result.signed_extreme.arcsec(), -1.08, 1e-6);
    EXPECT_EQ(r.e->repeat, 1);
    ASSERT_EQ(r.e->result.points.size(), 3U);
    EXPECT_NEAR(r.e->result.points[0].deviation.arcsec(), 0.36, 1e-6);
    // Supplementary: means over repeats 0.36, −1.20, 0.72 → max |mean| = 1.20″.
    ASSERT_TRUE(r.e->mean_over_repeats_arcsec.has_value());
    EXPECT_NEAR(*r.e->mean_over_repeats_arcsec, 1.20, 1e-6);

    ASSERT_TRUE(r.r.has_value());
    // 7.5: at 30°: 0.36, 0.72, 0 → mean 0.36, s = √((0 + 0.1296 + 0.1296)/2) = 0.36″;
    // at 60°: −1.08, −0.72, −1.80 → mean −1.2, s = √((0.0144 + 0.2304 + 0.36)/2) = 0.549909″;
    // at 90°: 0.72 thrice → 0. R = max = 0.549909″.
    ASSERT_EQ(r.r->points.size(), 3U);
    EXPECT_NEAR(r.r->points[0].r.arcsec(), 0.36, 1e-6);
    EXPECT_NEAR(r.r->points[1].r.arcsec(), 0.549909, 1e-6);
    EXPECT_NEAR(r.r->points[2].r.arcsec(), 0.0, 1e-6);
    EXPECT_NEAR(r.r->r.arcsec(), 0.549909, 1e-6);
    EXPECT_TRUE(has_flag(r, "r_repeats"));  // three repeats where 7.5 asks for ten

    // Pooled beside it (issue 11.7): ν = 2 at each point, s_p = √((0.1296 + 0.3024 + 0)/3)
    // = √0.144 = 0.379473″ with ν = 6.
    EXPECT_NEAR(r.r->pooled.arcsec(), 0.379473, 1e-6);
    EXPECT_EQ(r.r->pooled_dof, 6U);

    // Appendix A with R from this data, and u(θz) over the largest actual read delay, 5.5 s
    // (issue 11.7): 0.005 °/h = 0.005″/s, × 5.5 s = 0.0275″, /√3 = 0.015877″;
    // u_c = √(0.057735² + 0.046188² + 0.015877² + 0.549909²)
    //     = √(0.0033333 + 0.0021333 + 0.00025208 + 0.3024) = √0.3081188 = 0.555084″;
    // U = 2·u_c = 1.110169″, reported rounded up to two digits: u_c 0.56″, U 1.2″.
    ASSERT_TRUE(r.uncertainty.has_value());
    EXPECT_NEAR(r.uncertainty->budget.components[2].standard_uncertainty(), 0.015877, 1e-6);
    EXPECT_NEAR(r.uncertainty->expanded.uc, 0.555084, 1e-6);
    EXPECT_NEAR(r.uncertainty->expanded.u_expanded, 1.110169, 2e-6);
    EXPECT_DOUBLE_EQ(r.uncertainty->uc_reported, 0.56);
    EXPECT_DOUBLE_EQ(r.uncertainty->u_reported, 1.2);
    // u(r) has ν = 3 − 1 = 2.
    EXPECT_EQ(r.uncertainty->budget.components.back().dof, 2.0);
}

TEST(Analyze, SingleRepeatGivesEButNoRAndNoUncertainty) {
    const AnalysisResult r = analyze_text(kRefRows.substr(0, kRefRows.find("E,2")));
    ASSERT_TRUE(r.e.has_value());
    EXPECT_FALSE(r.r.has_value());
    EXPECT_FALSE(r.uncertainty.has_value());
    EXPECT_FALSE(r.e->mean_over_repeats_arcsec.has_value());
}

TEST(Analyze, RepeatabilityNeedsTwoRepeatsAtEveryPoint) {
    // Repeat 2 lacks the 90° point: that point has one repeat only.
    const std::string rows =
        "E,1,60,up,30,4.5,30,,30.0001\n"
        "E,1,60,up,90,5.5,90,,90.0002\n"
        "E,2,60,up,30,4.5,30,,30.0002\n";
    // The 90° row of repeat 1 is on line 3; its repeat cell is at column 3.
    EXPECT_THAT(error_of(rows),
                HasSubstr("s.csv:3:3: repeat: R (7.5) needs at least two repeats at every point; "
                          "point 90° has only one"));
}

TEST(Analyze, ReadingLaterThanTheAppendixABoundIsFlagged) {
    // 40 s from the run's start to the reading, where Appendix A assumes at most 30 s.
    const AnalysisResult r = analyze_text("E,1,60,up,30,40,30,,30.0001\n");
    EXPECT_TRUE(has_flag(r, "read_delay"));
    const AnalysisResult ok = analyze_text("E,1,60,up,30,29,30,,30.0001\n");
    EXPECT_FALSE(has_flag(ok, "read_delay"));
}

// Rate sets against the repeat 1 reference (M₆₀ = 30.0001, 59.9997, 90.0002):
//   10 °/s:  M = 30.0004, 60.0003, 90.0000
//   100 °/s: M = 30.0001, 59.9990, 90.0002
const std::string kRateRows =
    "E,1,10,up,30,7,30,,30.0004\n"
    "E,1,10,up,60,10,60,,60.0003\n"
    "E,1,10,up,90,13,90,,90.0000\n"
    "E,1,100,up,30,4.3,30,,30.0001\n"
    "E,1,100,up,60,4.6,60,,59.9990\n"
    "E,1,100,up,90,4.9,90,,90.0002\n";

TEST(Analyze, RateConsistencyBothVariants) {
    const AnalysisResult r = analyze_text(kRefRows + kRateRows);
    ASSERT_TRUE(r.cv.has_value());
    // From reference: 10 °/s at 60°: |60.0003 − 59.9997|/59.9997 = 0.0006/59.9997 → 1.000005e-3 %;
    // 100 °/s at 60°: 0.0007/59.9997 → 1.166672e-3 %, the largest (30°: 1e-3 %, 90°: 2.2e-4 %).
    EXPECT_NEAR(r.cv->result.from_reference_percent, 0.0007 / 59.9997 * 100.0, 1e-12);
    EXPECT_EQ(r.cv->result.worst_condition, "100 deg/s");
    EXPECT_DOUBLE_EQ(r.cv->result.worst_point.deg(), 60.0);
    // Range: at 60° the readings span 59.9990 … 60.0003 = 0.0013 → 2.166678e-3 %.
    EXPECT_NEAR(r.cv->result.range_percent, 0.0013 / 59.9997 * 100.0, 1e-12);
    EXPECT_EQ(r.cv->value(), r.cv->result.from_reference_percent);
    EXPECT_EQ(r.cv->reference, "60 deg/s");
    EXPECT_THAT(r.cv->conditions, ::testing::ElementsAre("10 deg/s", "100 deg/s"));
    EXPECT_FALSE(r.cg.has_value());

    AnalysisOptions range_opts;
    range_opts.consistency = metrology::ConsistencyVariant::range;
    const AnalysisResult rr = analyze_text(kRefRows + kRateRows, {}, range_opts);
    EXPECT_NEAR(rr.cv->value(), 0.0013 / 59.9997 * 100.0, 1e-12);
}

TEST(Analyze, RateConsistencyCarriesItsUncertainty) {
    // Issue 11.6: at the worst point (100 °/s, 60°) the two single readings each have
    // u = R = 0.549909″: √2 × 0.549909 = 0.777690″. Issue 23.4: each also drifts over its own
    // run, read at 4.6 s and 5 s, by up to 0.005 °/h = 0.005″/s (the station's default bound):
    // u_z = 0.005·√(4.6² + 5²)/√3 = 0.0196129″. u(ΔM) = √(0.777690² + 0.0196129²) = 0.777936″,
    // over |M₆₀| = 59.9997° = 215998.92″: u(Cv) = 3.60157e-4 %. Cv = 1.166672e-3 % exceeds
    // k·u = 7.20315e-4 %: it is resolved.
    const AnalysisResult r = analyze_text(kRefRows + kRateRows);
    ASSERT_TRUE(r.cv && r.cv->u_percent);
    EXPECT_NEAR(*r.cv->u_percent, 3.60157e-4, 1e-9);
    EXPECT_NEAR(r.cv->drift_term_arcsec, 0.0196129, 1e-7);
    EXPECT_DOUBLE_EQ(r.cv->earth_term_arcsec, 0.0);  // no latitude: no Earth term
    EXPECT_FALSE(r.cv->below_resolution);
    // With φ = 40° (and Appendix A's ψ = 0.1°) the readings' delays differ by 5 − 4.6 = 0.4 s:
    // u_E = 0.0201099″/s × 0.4 s / √3 = 0.00464418″.
    StationInputs site;
    site.latitude_deg = 40.0;
    const AnalysisResult e = analyze_text(kRefRows + kRateRows, site);
    ASSERT_TRUE(e.cv && e.cv->u_percent);
    EXPECT_NEAR(e.cv->earth_term_arcsec, 0.00464418, 1e-8);
}

TEST(Analyze, ACvBelowItsUncertaintyIsBelowResolution) {
    // Every 100 °/s reading is 0.00001° (0.036″) above the 60 °/s one: Cv at 30° is
    // 0.00001/30.0001 × 100 = 3.33332e-5 %, while u(Cv) there is √(2 × 0.549909² + u_z²)″ /
    // 108000.36″ × 100 = 7.2027e-4 %, u_z = 0.005·√(4.3² + 4.5²)/√3 = 0.0179676″ the two runs'
    // drift: far below k·u, so the result says "below resolution".
    const AnalysisResult r = analyze_text(kRefRows +
                                          "E,1,100,up,30,4.3,30,,30.00011\n"
                                          "E,1,100,up,60,4.6,60,,59.99971\n"
                                          "E,1,100,up,90,4.9,90,,90.00021\n");
    ASSERT_TRUE(r.cv && r.cv->u_percent);
    EXPECT_NEAR(r.cv->value(), 0.00001 / 30.0001 * 100.0, 1e-9);
    const double u_z = 0.005 * std::hypot(4.3, 4.5) / std::sqrt(3.0);
    EXPECT_NEAR(*r.cv->u_percent,
                std::sqrt(2.0 * 0.549909 * 0.549909 + u_z * u_z) / (30.0001 * 3600.0) * 100.0,
                1e-9);
    EXPECT_TRUE(r.cv->below_resolution);
}

TEST(Analyze, EveryLateEReadingIsFlaggedNotOnlyTheReference) {
    // Issue 11.4: the runner flags every reading later than the bound; analyze must raise the
    // same from raw.csv, also at the other rates (here 10 °/s, 31 s after its run's start).
    const AnalysisResult r = analyze_text(kRefRows + "E,1,10,up,30,31,30,,30.0004\n");
    int late = 0;
    for (const auto& f : r.flags) {
        late += f.code == "read_delay" ? 1 : 0;
    }
    EXPECT_EQ(late, 1);
}

TEST(Analyze, ConformityOfEAgainstTheInstrumentsMpe) {
    // kRefRows: E's signed extreme y = −1.08″; u_c = 0.555084″ (see above), and U = 1.2″ as
    // reported (the GUM's: with three repeats, ν = 2, the Monte Carlo does not run).
    // Guarded acceptance, w = U = 1.2″:
    //   MPE 3″: acceptance zone ±(3 − 1.2) = ±1.8″ holds −1.08 → pass. Probability of false
    //     acceptance Φ((−3 + 1.08)/0.555084) + 1 − Φ((3 + 1.08)/0.555084) = Φ(−3.458933)
    //     + 1 − Φ(7.3502) = 2.71160e-4.
    //   MPE 2″: zone ±0.8″ does not hold it, |y| < 2 + 1.2: undecided, within the limits;
    //     p_c = Φ((2 + 1.08)/u_c) − Φ((−2 + 1.08)/u_c) = 0.951281.
    // Simple acceptance, MPE 1″: |−1.08| > 1 → fail.
    StationInputs st;
    st.mpe_e_arcsec = 3.0;
    AnalysisResult r = analyze_text(kRefRows, st);
    ASSERT_TRUE(r.uncertainty && !r.uncertainty->monte_carlo);
    EXPECT_DOUBLE_EQ(r.uncertainty->u_reported, 1.2);
    ASSERT_EQ(r.conformity.size(), 1U);
    EXPECT_EQ(r.conformity[0].item, "E");
    EXPECT_EQ(r.conformity[0].statement.verdict, metrology::Verdict::pass);
    ASSERT_TRUE(r.conformity[0].statement.false_acceptance.has_value());
    EXPECT_NEAR(*r.conformity[0].statement.false_acceptance, 2.71160e-4, 1e-9);

    st.mpe_e_arcsec = 2.0;
    r = analyze_text(kRefRows, st);
    ASSERT_EQ(r.conformity.size(), 1U);
    EXPECT_EQ(r.conformity[0].statement.verdict, metrology::Verdict::undecided);
    EXPECT_TRUE(r.conformity[0].statement.within_limits);
    EXPECT_NEAR(r.conformity[0].statement.probability_of_conformance, 0.951281, 1e-6);

    st.mpe_e_arcsec = 1.0;
    st.guarded_acceptance = false;
    r = analyze_text(kRefRows, st);
    ASSERT_EQ(r.conformity.size(), 1U);
    EXPECT_EQ(r.conformity[0].statement.verdict, metrology::Verdict::fail);

    // Without a limit, no statement.
    EXPECT_TRUE(analyze_text(kRefRows).conformity.empty());

    // R = 0.549909″ from three repeats: u(R) = R/√(2·2) = 0.274955″, k·u = 0.549909″ (k = 2),
    // the guard band rounded up like a reported U (issue 23.7): 0.55″.
    // At most 1.2″: 0.549909 ≤ 1.2 − 0.55 = 0.65 → pass.
    StationInputs rs;
    rs.max_r_arcsec = 1.2;
    const AnalysisResult rr = analyze_text(kRefRows, rs);
    ASSERT_EQ(rr.conformity.size(), 1U);
    EXPECT_EQ(rr.conformity[0].item, "R");
    EXPECT_EQ(rr.conformity[0].statement.verdict, metrology::Verdict::pass);
    EXPECT_DOUBLE_EQ(rr.conformity[0].statement.guard_band, 0.55);
    ASSERT_TRUE(rr.r && rr.r->u_r);
    EXPECT_NEAR(rr.r->u_r->u, 0.549909 / 2.0, 1e-6);
}

TEST(Analyze, ARateTheTableCannotMeetTheLiteralBoundAtIsFlaggedOnce) {
    // Issue 11.3: 7.4's 2 s + θ/v holds the move θ/v + v/a only if v/a ≤ 2 s, i.e. a ≥ v/2.
    // With a = 120 °/s²: 100 °/s needs 50 (met); 300 °/s needs 150 (not met): one flag.
    StationInputs st;
    st.accel_deg_s2 = 120.0;
    const std::string rows = kRefRows + kRateRows +
                             "E,1,300,up,30,4.3,30,,30.0001\n"
                             "E,1,300,up,60,4.6,60,,59.9997\n"
                             "E,1,300,up,90,4.9,90,,90.0002\n";
    const AnalysisResult r = analyze_text(rows, st);
    int bound = 0;
    for (const auto& f : r.flags) {
        if (f.code == "rotation_bound") {
            ++bound;
            EXPECT_THAT(f.message, HasSubstr("at 300 deg/s"));
        }
    }
    EXPECT_EQ(bound, 1);
    st.accel_deg_s2 = 150.0;  // exactly v/2: the literal bound is met
    EXPECT_FALSE(has_flag(analyze_text(rows, st), "rotation_bound"));
}

TEST(Analyze, PointingConsistency) {
    // North at 60 °/s: M = 30.0001, 60.0000, 90.0008 against up (30.0001, 59.9997, 90.0002):
    // changes 0, 0.0003/59.9997 = 5.0e-4 %, 0.0006/90.0002 = 6.66665e-4 % → Cg at 90°, north.
    const AnalysisResult r = analyze_text(kRefRows +
                                          "E,1,60,north,30,4.5,30,,30.0001\n"
                                          "E,1,60,north,60,5,60,,60.0000\n"
                                          "E,1,60,north,90,5.5,90,,90.0008\n");
    ASSERT_TRUE(r.cg.has_value());
    EXPECT_NEAR(r.cg->value(), 0.0006 / 90.0002 * 100.0, 1e-12);
    EXPECT_EQ(r.cg->result.worst_condition, "north");
    EXPECT_DOUBLE_EQ(r.cg->result.worst_point.deg(), 90.0);
    EXPECT_EQ(r.cg->reference, "up");

    // The Earth term of u(Cg) at 90° (issue 11.6): the part of Ωe perpendicular to the axis,
    // through sin ψ = sin 0.1° = 0.00174533, at φ = 40°: north Ωe·sin φ·sin ψ = 15.041067 ×
    // 0.642788 × 0.00174533 = 0.0168746″/s, up Ωe·cos φ·sin ψ = 0.0201099″/s; both read 5.5 s
    // after their start: √(0.0928103² + 0.1106044²)/√3 = 0.1443852/1.7320508 = 0.0833601″.
    StationInputs site;
    site.latitude_deg = 40.0;
    const AnalysisResult e = analyze_text(kRefRows +
                                              "E,1,60,north,30,4.5,30,,30.0001\n"
                                              "E,1,60,north,60,5,60,,60.0000\n"
                                              "E,1,60,north,90,5.5,90,,90.0008\n",
                                          site);
    ASSERT_TRUE(e.cg && e.cg->u_percent);
    EXPECT_NEAR(e.cg->earth_term_arcsec, 0.0833601, 1e-6);
}

TEST(Analyze, RateConsistencyWithoutThe60Reference) {
    EXPECT_THAT(error_of("E,1,10,up,30,7,30,,30.0004\n"),
                HasSubstr("s.csv:2:5: rate_deg_s: Cv (7.6) needs the reference sequence at "
                          "60 deg/s pointing up"));
}

TEST(Analyze, PointingConsistencyWithoutTheUpReference) {
    EXPECT_THAT(
        error_of("E,1,60,east,30,4.5,30,,30.0004\n"),
        HasSubstr("s.csv:2:8: pointing: Cg (7.7) needs the reference sequence pointing up"));
}

TEST(Analyze, ComparedPointMissingFromTheReference) {
    EXPECT_THAT(error_of(kRefRows + "E,1,10,up,120,7,120,,120.0004\n"),
                HasSubstr("s.csv:11:11: point_deg: Cv (7.6): no reference reading (60 deg/s) at "
                          "point 120°"));
}

TEST(Analyze, ZeroReferenceAngleIsAnError) {
    // The reference reading at 30° is 0 (line 2, gyro_deg at column 22 after
    // "E,1,60,up,30,4.5,30,," = 21 characters); no relative change can be formed there.
    EXPECT_THAT(error_of("E,1,60,up,30,4.5,30,,0\nE,1,10,up,30,7,30,,30.0004\n"),
                HasSubstr("s.csv:2:22: gyro_deg: Cv (7.6): the reference reading at point 30° is "
                          "zero or within 1″ of it"));
}

TEST(Analyze, CalibrationPointAtZeroDegreesCannotFeedARelativeChange) {
    // A 0° point with readings 0.00001° and 0.00003° would give |0.00003 − 0.00001|/0.00001
    // = 200 %: noise over nothing. Both M_ref = 0.036″ (under 1″) and the nominal 0° refuse it.
    EXPECT_THAT(error_of("E,1,60,up,0,4.5,0,,0.00001\nE,1,10,up,0,7,0,,0.00003\n"),
                HasSubstr("s.csv:2:20: gyro_deg: Cv (7.6): the reference reading at point 0° is "
                          "zero or within 1″ of it"));
}

TEST(Analyze, SequenceThatFeedsNoItemIsAnError) {
    EXPECT_THAT(error_of(kRefRows + "E,1,10,north,30,7,30,,30.0004\n"),
                HasSubstr("these E readings feed no item"));
}

TEST(Analyze, DuplicateReadingIsAnError) {
    EXPECT_THAT(error_of("E,1,60,up,30,4.5,30,,30.0001\nE,1,60,up,30,4.5,30,,30.0002\n"),
                HasSubstr("s.csv:3:11: point_deg: duplicate reading: point 30° at 60 deg/s, up, "
                          "repeat 1 is already on line 2"));
}

}  // namespace
}  // namespace gyrocal::analysis
