// One result behind every output (issue 23.1/23.2), read back from the four outputs
// themselves: for each item, results.json, the Appendix B table, the PDF (pdftotext) and the
// DCC (XPath, validated against data/dcc) give the same Chinese name, the same value and the
// same U; the value is given to the last digit of U, worked out here from U alone. A
// test-only supplementary item, a catalogue row and a formula, appears in all four without a
// renderer knowing it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "dcc_support.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/report/appendix_b_table.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/dcc_xml.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/station/station.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::report {
namespace {

namespace fs = std::filesystem;
using test::XPathDoc;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

// A test-only supplementary item: the mean gyro reading at rest, in °/h of drift over the
// Bs series' span (a stand-in for an Allan deviation), with a made-up standard uncertainty.
analysis::SupplementaryItem mean_drift() {
    analysis::SupplementaryItem item;
    item.row.id = results::ItemId{"Md"};
    item.row.name_zh = "平均零位漂移";
    item.row.name_en = "mean zero drift";
    item.row.unit = "°/h";
    item.row.unit_ascii = "deg/h";
    item.row.supplementary = true;
    item.formula = [](const analysis::RawDataSet& data,
                      const analysis::AnalysisResult&) -> std::optional<results::Measured> {
        double first_t = 0.0, first_m = 0.0, last_t = 0.0, last_m = 0.0;
        bool any = false;
        for (const auto& r : data.readings) {
            if (r.item == analysis::Item::Bs && r.t_s && r.gyro_deg) {
                if (!any) {
                    first_t = *r.t_s;
                    first_m = *r.gyro_deg;
                }
                last_t = *r.t_s;
                last_m = *r.gyro_deg;
                any = true;
            }
        }
        if (!any || last_t <= first_t) {
            return std::nullopt;
        }
        results::Measured m;
        m.value = (last_m - first_m) / ((last_t - first_t) / 3600.0);
        m.u = std::abs(m.value) / 4.0 + 1e-6;
        return m;
    };
    return item;
}

// The decimals that show the last of U's two significant digits: 0.39 → 2, 0.00064 → 5.
int decimals_of(double u) {
    return std::max(0, 1 - static_cast<int>(std::floor(std::log10(u))));
}

TEST(OneResult, EveryItemHasTheSameNameValueAndUInAllFourOutputs) {
    REQUIRE_XMLLINT();
    const analysis::RawDataSet raw = analysis::read_raw_csv(kData);
    analysis::AnalysisOptions options;
    options.supplementary.push_back(mean_drift());
    const analysis::AnalysisResult result =
        analysis::analyze(raw, station::load_station(kStation).inputs, options);

    const nlohmann::ordered_json json = results_json(result);
    std::ostringstream table;
    write_appendix_b_table(table, result);

    CertificateInput in;
    in.language = Language::zh_en;
    in.identity.session_id = "S-2026-0100";
    in.identity.calibration_first = "2026-12-20";
    in.identity.calibration_last = "2026-12-21";
    in.result = &result;
    in.raw = &raw;
    const auto pdf = render_certificate_pdf(in);
    ASSERT_TRUE(pdf.ok());
    const test::TempDir dir;
    std::ofstream(dir.path() / "c.pdf", std::ios::binary)
        .write(reinterpret_cast<const char*>(pdf.value().data()),
               static_cast<std::streamsize>(pdf.value().size()));
    const std::string text = test::pdf_text(dir.path() / "c.pdf");
    const std::string xml = dcc_xml(in, pdf.value());
    const auto valid = test::validate_dcc(xml, dir.path());
    ASSERT_EQ(valid.status, 0) << valid.output;
    XPathDoc x(xml);
    ASSERT_TRUE(x.ok());

    ASSERT_EQ(json["items"].size(), 8U);  // the seven of Appendix B, then the supplementary
    for (const auto& item : json["items"]) {
        const std::string id = item["id"];
        const std::string zh = item["name_zh"];
        SCOPED_TRACE(id + " " + zh);
        ASSERT_FALSE(item["value"].is_null());  // the example campaign measures every item
        const double value = item["value"];
        const std::string statement = item["statement_en"];
        // The name and the statement, word for word, in the table and the certificate.
        EXPECT_THAT(table.str(), HasSubstr(zh));
        EXPECT_THAT(table.str(), HasSubstr(statement));
        EXPECT_THAT(text, HasSubstr(zh + " " + id));
        EXPECT_THAT(text, HasSubstr(statement));
        // The DCC: the same name, the value as measured and U as reported.
        const std::string real = "//dcc:results/dcc:result[dcc:name/dcc:content[@lang='zh']='" +
                                 zh + " " + id + "']/dcc:data/dcc:quantity/si:real";
        EXPECT_EQ(std::stod(x.one(real + "/si:value")), value);
        // An item without an uncertainty says so in every output (issue 23.4 asks one of
        // each; the models are the metrology's) and carries none in the DCC.
        if (item["U"].is_null()) {
            EXPECT_THAT(statement, HasSubstr("U not evaluated"));
            EXPECT_EQ(x.count(real + "/si:expandedUnc"), 0U);
            EXPECT_EQ(x.count(real + "/si:coverageInterval"), 0U);
            continue;
        }
        // U is stated to two digits, the value to U's last digit.
        const double u = item["U"];
        char digits[64];
        std::snprintf(digits, sizeof digits, "%.*f", decimals_of(u), u);
        EXPECT_THAT(statement, HasSubstr("U = " + std::string{digits}));
        std::snprintf(digits, sizeof digits, "%.*f", decimals_of(u), value);
        EXPECT_THAT(statement, StartsWith((id == "E" ? "±" : "") + std::string{digits}));
        if (x.count(real + "/si:expandedUnc") == 1) {
            EXPECT_EQ(std::stod(x.one(real + "/si:expandedUnc/si:uncertainty")), u);
            EXPECT_THAT(statement, HasSubstr("k = "));
        } else {
            // U from the Monte Carlo: its interval about the value, and no k anywhere.
            const double lo = std::stod(x.one(real + "/si:coverageInterval/si:intervalMin"));
            const double hi = std::stod(x.one(real + "/si:coverageInterval/si:intervalMax"));
            EXPECT_NEAR((hi - lo) / 2.0, u, 1e-12);
            EXPECT_THAT(statement, Not(HasSubstr("k = ")));
        }
    }
    EXPECT_THAT(text, HasSubstr("supplementary item (outside the specification)"));
}

}  // namespace
}  // namespace gyrocal::report
