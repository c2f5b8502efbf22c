// The certificate's layout and content as an assessor reads them (issue 12; ISO/IEC 17025
// 7.8.2.1 d: a unique identification on every page and "page i of n"): read back with
// poppler, word box by word box (pdftotext -bbox), never from the renderer's own numbers.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "gyrocal/station/station.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

// A4 in points with 20 mm margins, as a printer measures it: the footer's baseline sits 4 pt
// below the bottom margin (841.89 − 56.69 + 4 = 789.2), its 7.5 pt text reaching up to
// about 782; the body must end above 775.
constexpr double kFooterTop = 775.0;

struct Word {
    int page = 0;
    double x0, y0, x1, y1;
    std::string text;
};

struct Page {
    double height = 0.0;
    std::vector<Word> words;
};

std::vector<Page> word_boxes(const fs::path& pdf) {
    const auto r = test::run_tool("pdftotext -bbox " + test::quoted(pdf) + " -");
    EXPECT_EQ(r.status, 0) << r.output;
    std::vector<Page> pages;
    static const std::regex page_re(R"re(<page width="([0-9.]+)" height="([0-9.]+)">)re");
    static const std::regex word_re(
        R"re(<word xMin="([0-9.]+)" yMin="([0-9.]+)" xMax="([0-9.]+)" yMax="([0-9.]+)">([^<]*)</word>)re");
    std::size_t pos = 0;
    std::string line;
    const std::string& out = r.output;
    while (pos < out.size()) {
        auto end = out.find('\n', pos);
        if (end == std::string::npos) {
            end = out.size();
        }
        line = out.substr(pos, end - pos);
        pos = end + 1;
        std::smatch m;
        if (std::regex_search(line, m, page_re)) {
            pages.push_back({std::stod(m[2]), {}});
        } else if (std::regex_search(line, m, word_re) && !pages.empty()) {
            pages.back().words.push_back({static_cast<int>(pages.size()), std::stod(m[1]),
                                          std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), m[5]});
        }
    }
    return pages;
}

const analysis::RawDataSet& example_raw() {
    static const analysis::RawDataSet raw = analysis::read_raw_csv(kData);
    return raw;
}

// The example campaign's analysis with `n` flags more, in the runner's own form: a procedure
// file's absolute path, line and column, the reading, the detail.
analysis::AnalysisResult with_flags(std::size_t n) {
    analysis::AnalysisResult r =
        analysis::analyze(example_raw(), station::load_station(kStation).inputs);
    for (std::size_t i = 0; i < n; ++i) {
        r.flags.push_back(
            {i % 2 == 0 ? "frames_lost" : "sample_retried",
             "/build/tree/procedures/clause7/position-deviation.yaml:" + std::to_string(29 + i) +
                 ":11: reading " + std::to_string(100 + i) + ": " + std::to_string(i % 5 + 1) +
                 " gyro frame(s) lost in the DAQ's sequence during the reading"});
    }
    return r;
}

CertificateInput input(const analysis::AnalysisResult& result) {
    CertificateInput in;
    in.identity.session_id = "S-2026-0042";
    in.identity.instrument_manufacturer = "Example Gyro Works";
    in.identity.instrument_model = "RLG-90";
    in.identity.instrument_serial = "SN 4711-B";
    in.identity.date = "2026-12-21";
    in.identity.calibration_first = "2026-12-20";
    in.identity.calibration_last = "2026-12-21";
    in.laboratory.name = "Example Metrology Laboratory";
    in.laboratory.address = "1 Example Road, Beijing";
    in.laboratory.accreditation = "CNAS L0000";
    in.customer = {"ACME Instruments", "2 Customer Street"};
    in.status.issued = true;
    in.status.number = "GC-2026-0007";
    in.status.issue_date = "2026-12-21";
    in.status.signatory = {"Li Wei", "technical manager"};
    in.overrides.push_back({"turntable LT-300 serial T-0042 was due 2026-12-01",
                            "recalibration booked; checked against the angle standard", "demo"});
    in.result = &result;
    in.raw = &example_raw();
    return in;
}

bool overlap(const Word& a, const Word& b) {
    const double w = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
    const double h = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
    return w > 0.5 && h > 0.5;
}

TEST(CertificateLayout, FortyFlagsPaginateWithoutOverlapAndEveryPageSaysIofN) {
    const test::TempDir dir;
    const auto result = with_flags(40);
    const CertificateInput in = input(result);
    const fs::path pdf = dir.path() / "c.pdf";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    const auto pages = word_boxes(pdf);
    const int n = static_cast<int>(pages.size());
    ASSERT_GE(n, 6);  // the 17 flags of the example alone ran to six pages
    EXPECT_EQ(n, certificate_page_count(in));

    for (int i = 0; i < n; ++i) {
        const auto& words = pages[static_cast<std::size_t>(i)].words;
        ASSERT_FALSE(words.empty()) << "page " << i + 1;
        // No word overlaps another: no line drawn over another, none over the footer.
        for (std::size_t a = 0; a < words.size(); ++a) {
            for (std::size_t b = a + 1; b < words.size(); ++b) {
                EXPECT_FALSE(overlap(words[a], words[b]))
                    << "page " << i + 1 << ": '" << words[a].text << "' at (" << words[a].x0 << ", "
                    << words[a].y0 << ") overlaps '" << words[b].text << "' at (" << words[b].x0
                    << ", " << words[b].y0 << ")";
            }
        }
        // The body ends above the footer band; the band holds only the footer's line.
        std::string footer;
        for (const auto& w : words) {
            if (w.y1 > kFooterTop) {
                EXPECT_GT(w.y0, kFooterTop - 3.0)
                    << "page " << i + 1 << ": '" << w.text << "' reaches into the footer";
                footer += w.text + " ";
            }
            EXPECT_LT(w.x1, 595.3 - 56.0)
                << "page " << i + 1 << ": '" << w.text << "' runs past the right margin";
        }
        // "page i of n" and the certificate's number in every footer.
        const std::string of = "page " + std::to_string(i + 1) + " of " + std::to_string(n);
        EXPECT_THAT(footer, HasSubstr(of)) << "page " << i + 1;
        EXPECT_THAT(footer, HasSubstr("GC-2026-0007")) << "page " << i + 1;
        EXPECT_THAT(footer, HasSubstr("第 " + std::to_string(i + 1) + " 页 共 " +
                                      std::to_string(n) + " 页"));
    }

    // Every flag is there in plain words, with its reading, and no build path is.
    const std::string text = test::pdf_text(pdf);
    for (std::size_t i = 0; i < 40; ++i) {
        EXPECT_THAT(text, HasSubstr("reading " + std::to_string(100 + i) +
                                    " (procedure position-deviation.yaml, line " +
                                    std::to_string(29 + i) + ")"));
    }
    EXPECT_THAT(text, Not(HasSubstr("/build/tree")));
    EXPECT_THAT(text, Not(HasSubstr("[frames_lost]")));
}

TEST(CertificateLayout, PageOneSummarisesTheDeviationsAndNamesTheIssuer) {
    const test::TempDir dir;
    const auto result = with_flags(40);
    const CertificateInput in = input(result);
    const fs::path pdf = dir.path() / "c.pdf";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    const std::string page1 = test::pdf_text(pdf, 1, 1);
    // 17025 7.8.2.1 and 7.8.4.1, on page 1.
    for (const char* s :
         {"Example Metrology Laboratory", "1 Example Road, Beijing", "CNAS L0000",
          "ACME Instruments", "Example Gyro Works", "RLG-90", "SN 4711-B", "GC-2026-0007",
          "2026-12-20 – 2026-12-21", "JJF XXX-XXX", "coverage probability approximately 95 %"}) {
        EXPECT_THAT(page1, HasSubstr(s)) << s;
    }
    // The override and the deviations by kind: the 40 flags added, 20 of each kind. The
    // example's own 17 (16 late readings at 7.6's slow rates and one rotation bound) are the
    // method's, stated apart (issue 23.5).
    EXPECT_THAT(page1, HasSubstr("Override: turntable LT-300 serial T-0042 was due 2026-12-01"));
    EXPECT_THAT(page1, Not(HasSubstr("reading taken late")));
    EXPECT_THAT(test::pdf_text(pdf, 1, 2), HasSubstr("Notes the method itself causes"));
    // Page 1 now holds the table of the 12 Eᵢ and Rᵢ too, so the list may go on to page 2.
    const std::string pages12 = test::pdf_text(pdf, 1, 2);
    EXPECT_THAT(pages12, HasSubstr("gyro data frames lost × 20"));
    EXPECT_THAT(pages12, HasSubstr("sample lost and taken again × 20"));
    EXPECT_THAT(page1, HasSubstr("标度因数"));
    // The signatory is on the certificate (page 1 or 2, as page 1 fills).
    EXPECT_THAT(test::pdf_text(pdf, 1, 2), HasSubstr("Li Wei, technical manager"));
}

TEST(CertificateLayout, TheChineseFontIsEmbedded) {
    const test::TempDir dir;
    const auto result = with_flags(0);
    CertificateInput in = input(result);
    in.language = Language::zh;
    const fs::path pdf = dir.path() / "c.pdf";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    const auto fonts = test::run_tool("pdffonts " + test::quoted(pdf));
    ASSERT_EQ(fonts.status, 0) << fonts.output;
    // pdffonts: name, type, encoding, then "emb sub uni": the CJK face embedded (a subset).
    EXPECT_TRUE(std::regex_search(fonts.output, std::regex(R"(NotoSansCJK\S*\s.*\byes\s+yes\b)")))
        << fonts.output;
    const std::string page1 = test::pdf_text(pdf, 1, 1);
    for (const char* s : {"校准证书", "标度因数", "标度因数线性度", "零位漂移", "角位置测量偏差",
                          "角位置测量重复性", "速率一致性", "指向一致性", "测量不确定度"}) {
        EXPECT_THAT(page1, HasSubstr(s)) << s;
    }
    // Chinese only: the English labels are not there.
    EXPECT_THAT(page1, Not(HasSubstr("scale factor K")));
    EXPECT_THAT(page1, Not(HasSubstr("page 1 of")));
}

TEST(CertificateLayout, ADraftSaysSoOnEveryPage) {
    const test::TempDir dir;
    const auto result = with_flags(0);
    CertificateInput in = input(result);
    in.status = {};
    in.language = Language::en;
    const fs::path pdf = dir.path() / "c.pdf";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    const auto pages = word_boxes(pdf);
    ASSERT_FALSE(pages.empty());
    for (std::size_t i = 0; i < pages.size(); ++i) {
        std::string footer;
        for (const auto& w : pages[i].words) {
            if (w.y1 > kFooterTop) {
                footer += w.text + " ";
            }
        }
        EXPECT_THAT(footer, HasSubstr("DRAFT · session S-2026-0042")) << "page " << i + 1;
    }
    EXPECT_THAT(test::pdf_text(pdf, 1, 1), HasSubstr("DRAFT: not issued"));
}

TEST(PlainFlag, TakesTheRunnersLocationApart) {
    const PlainFlag p = plain_flag(
        {"frames_lost",
         "/home/ci/gyrocal/procedures/clause7/full.yaml:212:7: reading 142: 3 gyro frame(s) lost "
         "in the DAQ's sequence during the reading"});
    EXPECT_EQ(p.title_en, "gyro data frames lost");
    EXPECT_EQ(p.title_zh, "陀螺数据帧丢失");
    ASSERT_TRUE(p.reading.has_value());
    EXPECT_EQ(*p.reading, 142);
    EXPECT_EQ(p.where, "procedure full.yaml, line 212");
    EXPECT_EQ(p.detail, "3 gyro frame(s) lost in the DAQ's sequence during the reading");
}

TEST(PlainFlag, KeepsAMessageWithoutALocationAndCutsOtherPaths) {
    const PlainFlag p = plain_flag({"k_runs", "7.1 asks for six runs; 4 given"});
    EXPECT_EQ(p.where, "");
    EXPECT_FALSE(p.reading.has_value());
    EXPECT_EQ(p.detail, "7.1 asks for six runs; 4 given");
    const PlainFlag q = plain_flag({"x", "raw.csv:144: see /var/lib/gyrocal/run/raw.csv, row 3"});
    // Issue 23.5: no raw.csv line numbers and no path of the station's machine on the
    // certificate (results.json keeps the lines).
    EXPECT_EQ(q.where.find("144"), std::string::npos) << q.where;
    EXPECT_EQ(q.detail.find("/var/lib"), std::string::npos) << q.detail;
    EXPECT_NE(q.detail.find("raw.csv"), std::string::npos) << q.detail;
    EXPECT_EQ(q.title_en, "x");  // an unknown code keeps its name
}

TEST(PlainFlag, SummaryCountsEachKindInTheOrderFirstRaised) {
    const std::vector<analysis::Flag> flags{
        {"read_delay", "a"}, {"frames_lost", "b"}, {"read_delay", "c"}};
    EXPECT_EQ(flag_summary(flags, false), "reading taken late × 2, gyro data frames lost × 1");
    EXPECT_EQ(flag_summary(flags, true), "读数延迟 × 2；陀螺数据帧丢失 × 1");
}

}  // namespace
}  // namespace gyrocal::report
