// The result value the analysis builds once (issue 23.1): every catalogue item, in order, with
// its value, U and statement; the point table of Eᵢ and Rᵢ; and a supplementary item added by
// a row and a formula. Figures worked by hand in the comments.

#include "gyrocal/analysis/result_set.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/metrology/rounding.hpp"

namespace gyrocal::analysis {
namespace {

using results::ItemId;
using results::Language;

const std::string kHeader =
    "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n";

// K₁ = 2770, K₂ = 2769, K₃ = 2771 counts/° (as analyze_test's kKRows).
const std::string kKRows =
    "K,1,60,up,60,3,60,166200,\n"
    "K,1,60,up,120,4,120,332280,\n"
    "K,1,60,up,180,5,180,498780,\n";

// Two repeats at 30°, 60°, 90° (60 °/s, up). Eᵢ of repeat 1: +0.36″, −0.36″, +0.72″; of
// repeat 2: +0.72″, −0.36″, 0″. Rᵢ = |a − b|/√2: 0.254558″, 0″, 0.509117″.
const std::string kERows =
    "E,1,60,up,30,4,30,,30.0001\n"
    "E,1,60,up,60,5,60,,59.9999\n"
    "E,1,60,up,90,6,90,,90.0002\n"
    "E,2,60,up,30,4,30,,30.0002\n"
    "E,2,60,up,60,5,60,,59.9999\n"
    "E,2,60,up,90,6,90,,90.0000\n";

AnalysisResult analyze_text(const std::string& rows, const AnalysisOptions& options = {}) {
    return analyze(parse_raw_csv(kHeader + rows, "s.csv"), StationInputs{}, options);
}

TEST(ResultValue, EveryCatalogueItemInOrderMeasuredOrNot) {
    const AnalysisResult r = analyze_text(kKRows);
    const auto& items = r.results.items;
    ASSERT_EQ(items.size(), 7U);
    const char* order[] = {"K", "Kl", "Bs", "E", "R", "Cv", "Cg"};
    for (std::size_t i = 0; i < items.size(); ++i) {
        EXPECT_EQ(items[i].id().symbol(), order[i]);
    }
    // u(Kᵢ) = (1/√6)/θᵢ; u(K) = √(Σu(Kᵢ)²)/3 = 0.40825·√(1/60² + 1/120² + 1/180²)/3
    // = 0.40825 × 0.019445/3 = 0.0026461 counts/°; U = 0.0052922 → 0.0053, last digit
    // 0.0001: K = 2770.0000 counts/°.
    const double u_k =
        (1.0 / std::sqrt(6.0)) * std::sqrt(1.0 / 3600.0 + 1.0 / 14400.0 + 1.0 / 32400.0) / 3.0;
    const auto& k = r.results.at(ItemId::K);
    ASSERT_TRUE(k.uncertainty);
    EXPECT_NEAR(k.uncertainty->standard, u_k, 1e-12);
    EXPECT_DOUBLE_EQ(k.uncertainty->expanded, 0.0053);
    EXPECT_EQ(results::statement(k, Language::en),
              "2770.0000 counts/° (U = 0.0053 counts/°, k = 2)");
    // Kl = 200/2770 = 0.0722022 %: three digits without a U, 0.0722 %.
    const auto& kl = r.results.at(ItemId::Kl);
    ASSERT_TRUE(kl.value);
    EXPECT_NEAR(*kl.value, 200.0 / 2770.0, 1e-9);
    if (!r.k->result.u_linearity) {
        EXPECT_EQ(results::statement(kl, Language::en), "0.0722 % (U not evaluated)");
    } else {
        // Where metrology gives u(Kl), U is k·u rounded up to two digits.
        EXPECT_DOUBLE_EQ(kl.uncertainty->expanded,
                         metrology::round_up_significant(r.k->result.u_linearity->expanded, 2));
    }
    EXPECT_EQ(results::statement(r.results.at(ItemId::E), Language::zh), "未测量");
    EXPECT_FALSE(r.results.at(ItemId::Cv).value);
    EXPECT_TRUE(r.results.points.empty());
}

TEST(ResultValue, ThePointTableHoldsEachEiWithItsRi) {
    const AnalysisResult r = analyze_text(kERows);
    const auto& points = r.results.points;
    ASSERT_EQ(points.size(), 3U);
    EXPECT_DOUBLE_EQ(points[0].nominal_deg, 30.0);
    EXPECT_NEAR(points[0].e_arcsec, 0.36, 1e-9);
    EXPECT_NEAR(points[1].e_arcsec, -0.36, 1e-9);
    EXPECT_NEAR(points[2].e_arcsec, 0.72, 1e-9);
    ASSERT_TRUE(points[0].r_arcsec && points[1].r_arcsec && points[2].r_arcsec);
    EXPECT_NEAR(*points[0].r_arcsec, 0.36 / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(*points[1].r_arcsec, 0.0, 1e-9);
    EXPECT_NEAR(*points[2].r_arcsec, 0.72 / std::sqrt(2.0), 1e-9);
    EXPECT_EQ(points[0].repeats, 2U);
    // E = max |Eᵢ| = 0.72″ with the Appendix A U as the analysis reported it, to U's digit.
    const auto& e = r.results.at(ItemId::E);
    ASSERT_TRUE(e.value && e.uncertainty);
    EXPECT_NEAR(*e.value, 0.72, 1e-9);
    EXPECT_DOUBLE_EQ(e.uncertainty->expanded, r.uncertainty->u_reported);
    EXPECT_DOUBLE_EQ(e.quantum, r.uncertainty->quantum);
    EXPECT_EQ(e.uncertainty->source == results::UncertaintySource::monte_carlo,
              r.uncertainty->u_from_monte_carlo);
    // R = max Rᵢ = 0.509117″.
    EXPECT_NEAR(*r.results.at(ItemId::R).value, 0.72 / std::sqrt(2.0), 1e-9);
}

TEST(ResultValue, ASupplementaryItemIsARowAndAFormula) {
    // A test-only item: the first run's K₁ = C₁/θ₁ = 166200/60 = 2770 counts/°, with its count
    // resolution u = (1/√6)/60 = 0.0068041: U = 0.013608 → 0.014, last digit 0.001.
    SupplementaryItem k1;
    k1.row.id = ItemId{"K1"};
    k1.row.name_zh = "首次标度因数";
    k1.row.name_en = "first-run scale factor";
    k1.row.unit = "counts/°";
    k1.row.unit_ascii = "counts/deg";
    k1.row.supplementary = true;
    k1.formula = [](const RawDataSet& data,
                    const AnalysisResult&) -> std::optional<results::Measured> {
        for (const auto& row : data.readings) {
            if (row.item == Item::K) {
                results::Measured m;
                m.value = *row.gyro_counts / *row.point_deg;
                m.u = (1.0 / std::sqrt(6.0)) / *row.point_deg;
                return m;
            }
        }
        return std::nullopt;
    };
    AnalysisOptions options;
    options.supplementary.push_back(k1);
    const AnalysisResult r = analyze_text(kKRows, options);
    ASSERT_EQ(r.results.items.size(), 8U);
    const auto& item = r.results.items.back();
    EXPECT_EQ(item.id().symbol(), "K1");
    EXPECT_TRUE(item.definition.supplementary);
    EXPECT_EQ(results::statement(item, Language::en),
              "2770.000 counts/° (U = 0.014 counts/°, k = 2)");
    // Without its readings it is "not measured", like any item.
    const AnalysisResult none = analyze_text(kERows, options);
    EXPECT_EQ(results::statement(none.results.items.back(), Language::en), "not measured");
}

}  // namespace
}  // namespace gyrocal::analysis
