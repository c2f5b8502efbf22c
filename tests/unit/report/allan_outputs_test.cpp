// Issue 27.4: the Allan deviation on the outputs. With a static record the analysis gives the
// five noise terms as supplementary catalogue rows (outside the specification) and the curve;
// results.json has both, the certificate a supplementary page with the plot and the terms, and
// the DCC the resolved terms as supplementary results, still valid against data/dcc.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "dcc_support.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/dcc_xml.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/station/station.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::report {
namespace {

using test::XPathDoc;
using ::testing::HasSubstr;

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

constexpr double kTruthN = 0.05;  // °/√h
constexpr double kTruthK = 5.0;   // °/h/√h: the lines cross at τ = √3 N/K = 62 s

// 2·10⁵ samples at 1 Hz of white rate noise and a random walk of the rate, each interval the
// exact integral of the continuous process (as tests/unit/metrology/allan_test.cpp makes them).
std::shared_ptr<const metrology::StaticRecord> static_record() {
    std::mt19937_64 rng{5};
    std::normal_distribution<double> z;
    auto r = std::make_shared<metrology::StaticRecord>();
    r->tau0_s = 1.0;
    r->counts_per_deg = 2768.0;
    double rate = 10.0 / 3600.0, angle = 0.0;
    const double white = kTruthN / 60.0, walk = kTruthK / 216000.0;
    for (int i = 0; i < 200'000; ++i) {
        r->counts.push_back(angle * r->counts_per_deg);
        const double z1 = z(rng), z2 = z(rng);
        angle += rate + white * z(rng) + walk * (0.5 * z1 + z2 / std::sqrt(12.0));
        rate += walk * z1;
    }
    return r;
}

struct Analysed {
    analysis::RawDataSet raw;
    analysis::AnalysisResult with;
    analysis::AnalysisResult without;
};

const Analysed& analysed() {
    static const Analysed a = [] {
        Analysed out;
        out.raw = analysis::read_raw_csv(kData);
        const auto inputs = station::load_station(kStation).inputs;
        out.without = analysis::analyze(out.raw, inputs);
        analysis::AnalysisOptions options;
        options.static_record = static_record();
        out.with = analysis::analyze(out.raw, inputs, options);
        return out;
    }();
    return a;
}

CertificateInput certificate(const analysis::AnalysisResult& r) {
    CertificateInput in;
    in.language = Language::zh_en;
    in.identity.session_id = "S-2026-0127";
    in.identity.calibration_first = "2026-12-24";
    in.identity.calibration_last = "2026-12-24";
    in.result = &r;
    in.raw = &analysed().raw;
    return in;
}

TEST(AllanOutputs, ResultsJsonHasTheCurveAndTheFiveSupplementaryItems) {
    const auto& a = analysed();
    ASSERT_TRUE(a.with.allan);
    const auto j = results_json(a.with);
    EXPECT_FALSE(results_json(a.without).contains("allan"));
    const auto& allan = j.at("allan");
    // m = 1 … 2¹⁶: 2·2¹⁶ = 131072 ≤ N − 1 < 2·2¹⁷.
    EXPECT_EQ(allan.at("tau_s").size(), 17U);
    EXPECT_EQ(allan.at("n_terms").at(0).get<std::size_t>(), 199'998U);
    const auto& items = j.at("items");
    ASSERT_EQ(items.size(), 12U);  // the seven, then Q, N, B, K, R
    const char* ids[] = {"ADEV.Q", "ADEV.N", "ADEV.B", "ADEV.K", "ADEV.R"};
    for (std::size_t i = 0; i < 5; ++i) {
        const auto& item = items.at(7 + i);
        EXPECT_EQ(item.at("id"), ids[i]);
        EXPECT_EQ(item.at("supplementary"), true);
    }
    const auto& n = items.at(8);
    EXPECT_EQ(n.at("unit"), "deg/sqrt(h)");
    EXPECT_NEAR(n.at("value").get<double>(), kTruthN, 0.05 * kTruthN);
    EXPECT_EQ(n.at("value").get<double>(), allan.at("noise").at("arw_deg_sqrt_h").get<double>());
    EXPECT_EQ(n.at("k"), 2.0);
    EXPECT_NEAR(items.at(10).at("value").get<double>(), kTruthK, 0.1 * kTruthK);
    // Not resolved in the record: no value, null in the curve's noise.
    EXPECT_TRUE(items.at(9).at("value").is_null());
    EXPECT_TRUE(allan.at("noise").at("bias_instability_deg_h").is_null());
    // Analysed, not resolved: said so, in both languages, never "not measured" (the record was
    // there); the measured items say they are resolved.
    EXPECT_EQ(items.at(9).at("statement_en"), "not resolved");
    EXPECT_EQ(items.at(9).at("statement_zh"), "未分辨");
    EXPECT_EQ(items.at(9).at("resolved"), false);
    EXPECT_EQ(n.at("resolved"), true);
}

TEST(AllanOutputs, TheCertificateHasASupplementaryPageAndTheDccValidates) {
    REQUIRE_XMLLINT();
    const auto& a = analysed();
    const auto in = certificate(a.with);
    // One page more than without the record: the supplementary page.
    EXPECT_EQ(certificate_page_count(in), certificate_page_count(certificate(a.without)) + 1);
    const auto pdf = render_certificate_pdf(in);
    ASSERT_TRUE(pdf.ok());
    const test::TempDir dir;
    std::ofstream(dir.path() / "c.pdf", std::ios::binary)
        .write(reinterpret_cast<const char*>(pdf.value().data()),
               static_cast<std::streamsize>(pdf.value().size()));
    const int last = certificate_page_count(in);
    const std::string page = test::pdf_text(dir.path() / "c.pdf", last, last);
    EXPECT_THAT(page, HasSubstr("Allan-deviation analysis (outside the specification)"));
    EXPECT_THAT(page, HasSubstr("角度随机游走 N"));
    EXPECT_THAT(page, HasSubstr("not resolved"));  // B, Q, R
    EXPECT_THAT(page, HasSubstr("200000"));        // the samples
    EXPECT_THAT(page, HasSubstr("σ(τ) / (°/h)"));  // the plot's axis

    const std::string xml = dcc_xml(in, pdf.value());
    const auto valid = test::validate_dcc(xml, dir.path());
    ASSERT_EQ(valid.status, 0) << valid.output;
    XPathDoc x(xml);
    ASSERT_TRUE(x.ok());
    const std::string result =
        "//dcc:results/dcc:result[dcc:name/dcc:content[@lang='en']='angle random walk (Allan "
        "deviation) ADEV.N']";
    ASSERT_EQ(x.count(result), 1U);
    const auto json = results_json(a.with);
    EXPECT_EQ(std::stod(x.one(result + "/dcc:data/dcc:quantity/si:real/si:value")),
              json.at("items").at(8).at("value").get<double>());
    EXPECT_EQ(x.one(result + "/dcc:data/dcc:quantity/si:real/si:unit"),
              "\\degree\\hour\\tothe{-0.5}");
    EXPECT_THAT(x.one(result + "/dcc:data/dcc:quantity/dcc:description/dcc:content"),
                HasSubstr("supplementary item, outside the specification"));
    // B is not resolved: not in the DCC (an item not measured is left out).
    EXPECT_EQ(x.count("//dcc:results/dcc:result[contains(dcc:name/dcc:content, 'ADEV.B')]"), 0U);
}

}  // namespace
}  // namespace gyrocal::report
