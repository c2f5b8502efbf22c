// A supplementary item (issue 23.1, "the next one is an Allan deviation") is a catalogue row
// and its formula, both here in the test tree: it appears in results.json and the Appendix B
// table without a line of either renderer knowing it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/results_json.hpp"

namespace gyrocal {
namespace {

using ::testing::HasSubstr;

const std::string kHeader =
    "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n";

// Four Bs readings 300 s apart: M = 0, 0.001, 0.003, 0.002 °.
const std::string kBsRows =
    "Bs,1,,up,,0,,,0\n"
    "Bs,1,,up,,300,,,0.001\n"
    "Bs,1,,up,,600,,,0.003\n"
    "Bs,1,,up,,900,,,0.002\n";

// A test-only item: the Allan deviation at τ = 300 s of the Bs readings' rates. The rates of
// the three intervals are 0.001, 0.002, −0.001 ° per 300 s, i.e. 0.012, 0.024, −0.012 °/h;
// the Allan variance ½·mean((yₖ₊₁ − yₖ)²) = ½·(0.012² + 0.036²)/2 = 0.00036 (°/h)², so
// σ = √0.00036 = 0.018974 °/h. Its uncertainty here: σ/√(2(n − 1)) with n = 2 differences,
// 0.018974/√2 = 0.013416 °/h; U = 0.026833 → 0.027 °/h, last digit 0.001: "0.019 °/h".
analysis::SupplementaryItem allan_deviation() {
    analysis::SupplementaryItem s;
    s.row.id = results::ItemId{"ADEV"};
    s.row.name_zh = "阿伦偏差";
    s.row.name_en = "Allan deviation (τ = 300 s)";
    s.row.clause = "supplementary";
    s.row.unit = "°/h";
    s.row.unit_ascii = "deg/h";
    s.row.uncertainty_model = "σ/√(2(n − 1)) of n differences";
    s.row.supplementary = true;
    s.formula = [](const analysis::RawDataSet& data,
                   const analysis::AnalysisResult&) -> std::optional<results::Measured> {
        std::vector<double> rates;
        const analysis::RawReading* last = nullptr;
        for (const auto& r : data.readings) {
            if (r.item != analysis::Item::Bs) {
                continue;
            }
            if (last != nullptr) {
                rates.push_back((*r.gyro_deg - *last->gyro_deg) / (*r.t_s - *last->t_s) * 3600.0);
            }
            last = &r;
        }
        if (rates.size() < 2) {
            return std::nullopt;
        }
        double sum = 0.0;
        for (std::size_t i = 0; i + 1 < rates.size(); ++i) {
            sum += (rates[i + 1] - rates[i]) * (rates[i + 1] - rates[i]);
        }
        const double n = static_cast<double>(rates.size() - 1);
        results::Measured m;
        m.value = std::sqrt(sum / n / 2.0);
        m.u = m.value / std::sqrt(2.0 * (n - 1.0));
        return m;
    };
    return s;
}

analysis::AnalysisResult analysed() {
    analysis::AnalysisOptions options;
    options.supplementary.push_back(allan_deviation());
    return analysis::analyze(analysis::parse_raw_csv(kHeader + kBsRows, "bs.csv"), {}, options);
}

TEST(SupplementaryItem, AppearsInResultsJsonWithItsStatement) {
    const auto j = report::results_json(analysed());
    const auto& items = j.at("items");
    ASSERT_EQ(items.size(), 8U);
    const auto& adev = items.at(7);
    EXPECT_EQ(adev.at("id"), "ADEV");
    EXPECT_EQ(adev.at("name_zh"), "阿伦偏差");
    EXPECT_EQ(adev.at("supplementary"), true);
    EXPECT_EQ(adev.at("unit"), "deg/h");
    EXPECT_NEAR(adev.at("value").get<double>(), std::sqrt(0.00036), 1e-12);
    EXPECT_DOUBLE_EQ(adev.at("U").get<double>(), 0.027);
    EXPECT_EQ(adev.at("k"), 2.0);
    EXPECT_EQ(adev.at("statement_en"), "0.019 °/h (U = 0.027 °/h, k = 2)");
    EXPECT_EQ(adev.at("statement_zh"), "0.019 °/h (U = 0.027 °/h, k = 2)");
    // The seven come first, by the catalogue; Bs is measured, the others not.
    EXPECT_EQ(items.at(2).at("id"), "Bs");
    EXPECT_EQ(items.at(2).at("name_zh"), "零位漂移");
    EXPECT_TRUE(items.at(2).at("value").is_number());
    EXPECT_TRUE(items.at(0).at("value").is_null());
    EXPECT_EQ(items.at(0).at("statement_en"), "not measured");
    // The fields readers had keep their place.
    EXPECT_TRUE(j.at("K").is_null());
    EXPECT_TRUE(j.at("Bs").at("value").is_number());
    EXPECT_TRUE(j.at("Bs").contains("U"));
}

TEST(SupplementaryItem, AppearsInTheAppendixBTable) {
    std::ostringstream out;
    report::write_appendix_b_table(out, analysed());
    EXPECT_THAT(out.str(), HasSubstr("Allan deviation (τ = 300 s) ADEV"));
    EXPECT_THAT(out.str(), HasSubstr("阿伦偏差"));
    // 0.019 < 0.027: below its U, marked and explained in the footnote.
    EXPECT_THAT(out.str(), HasSubstr(" * below its expanded uncertainty"));
    EXPECT_THAT(out.str(), HasSubstr("0.019 °/h (U = 0.027 °/h, k = 2) *  [supplementary]"))
        << out.str();
}

}  // namespace
}  // namespace gyrocal
