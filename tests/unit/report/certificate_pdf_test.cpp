// The certificate PDF, read back with the real poppler tools: its page count (pdfinfo), its
// text (pdftotext) and that every page renders (pdftoppm).

#include "gyrocal/report/certificate_pdf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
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

using Run = test::ToolRun;
using test::quoted;
const auto shell = test::run_tool;

// The poppler tools are a test dependency: missing, the test fails (never skips) and says how
// to get them.
bool have_poppler() {
    return shell("command -v pdfinfo && command -v pdftotext && command -v pdftoppm").status == 0;
}
#define REQUIRE_POPPLER()                                                                        \
    ASSERT_TRUE(have_poppler())                                                                  \
        << "pdfinfo/pdftotext/pdftoppm not found: install poppler-utils (scripts/test installs " \
           "it, it is in GYROCAL_PACKAGES of scripts/lib/common.sh)"

int pdf_pages(const fs::path& pdf) {
    const Run r = shell("pdfinfo " + quoted(pdf));
    EXPECT_EQ(r.status, 0) << r.output;
    const auto at = r.output.find("Pages:");
    if (at == std::string::npos) {
        ADD_FAILURE() << "pdfinfo printed no page count:\n" << r.output;
        return -1;
    }
    return std::stoi(r.output.substr(at + 6));
}

std::string pdf_text(const fs::path& pdf) {
    return test::pdf_text(pdf);
}

// Renders every page at 30 dpi and checks one PNG per page came out.
void expect_renders(const fs::path& pdf, int pages, const fs::path& dir) {
    const Run r = shell("pdftoppm -r 30 -png " + quoted(pdf) + " " + quoted(dir / "page"));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_THAT(r.output, Not(HasSubstr("Error"))) << r.output;
    int pngs = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() == ".png" && fs::file_size(e.path()) > 0) {
            ++pngs;
        }
    }
    EXPECT_EQ(pngs, pages);
}

// Rounds x > 0 up to two significant digits and prints it with exactly those digits,
// independently of the library's metrology::round_up_significant: 0.2808 → "0.29".
std::string round_up_two_digits(double x) {
    const int e = static_cast<int>(std::floor(std::log10(x)));  // 0.2808 → −1
    const double quantum = std::pow(10.0, e - 1);               // → 0.01
    const double up = std::ceil(x / quantum * (1.0 - 1e-12)) * quantum;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, 1 - e), up);
    return buf;
}

struct Example {
    analysis::RawDataSet raw;
    analysis::AnalysisResult result;
};

const Example& example() {
    static const Example ex = [] {
        Example e;
        e.raw = analysis::read_raw_csv(kData);
        e.result = analysis::analyze(e.raw, station::load_station(kStation).inputs);
        return e;
    }();
    return ex;
}

CertificateInput example_input() {
    CertificateInput in;
    in.language = Language::en;  // the labels these tests look for; zh-en has its own tests
    in.identity.session_id = "S-2024-0117";
    in.identity.instrument_model = "RLG-90 goniometer";
    in.identity.instrument_serial = "SN 4711-B";
    in.identity.station_name = "example lab, bay 2";
    in.identity.operator_name = "A. Operator";
    in.identity.date = "2024-05-17";
    in.identity.procedure = "full.yaml";
    in.identity.procedure_hash = "sha256:0123abcd";
    in.conditions = {19.8, 20.4, 41.0, 47.5};
    StandardUsed table;
    table.role = "turntable";
    table.name = "precision low-speed turntable";
    table.model = "LT-300";
    table.serial = "T-0042";
    table.certificate = "CNAS 2024-118";
    in.standards = {table};
    in.result = &example().result;
    in.raw = &example().raw;
    return in;
}

TEST(RoundUpTwoDigits, WorkedExamples) {
    EXPECT_EQ(round_up_two_digits(0.2808), "0.29");
    EXPECT_EQ(round_up_two_digits(0.2903), "0.30");
    EXPECT_EQ(round_up_two_digits(0.30), "0.30");
    EXPECT_EQ(round_up_two_digits(1.234), "1.3");
}

TEST(CertificatePdf, FullCampaignHasFivePagesWithTheItemsAndU) {
    REQUIRE_POPPLER();
    const test::TempDir dir;
    const fs::path pdf = dir.path() / "certificate.pdf";
    const CertificateInput in = example_input();
    ASSERT_TRUE(example().result.uncertainty && example().result.cv && example().result.cg);

    const auto written = write_certificate_pdf(in, pdf);
    ASSERT_TRUE(written.ok()) << written.error().describe();
    ASSERT_TRUE(fs::exists(pdf));
    EXPECT_FALSE(fs::exists(dir.path() / ".certificate.pdf.tmp"));

    // Page 1 the identity, Appendix B and the deviations' summary, running on to page 2 with
    // the calibration's details, conditions, standards and authorisation; page 3 the budget,
    // the Monte Carlo, the inputs and the 17 flags, which run on to page 4 with the method
    // notes (text flows on at the footer), then the plots three to a page: E, R, Bs on page 5,
    // Cv and Cg on page 6 (the example campaign has all five).
    EXPECT_EQ(pdf_pages(pdf), 6);
    EXPECT_EQ(certificate_page_count(in), 6);

    const std::string text = pdf_text(pdf);
    for (const char* item : {"scale factor K", "scale-factor linearity Kl", "zero drift Bs",
                             "angular position deviation E", "angular position repeatability R",
                             "rate consistency Cv", "pointing consistency Cg"}) {
        EXPECT_THAT(text, HasSubstr(item)) << item;
    }
    // U from the unrounded u_c: k = 2 (the default), U = 2·u_c rounded up to two digits.
    const double uc = example().result.uncertainty->expanded.uc;
    const std::string u = round_up_two_digits(2.0 * uc);
    EXPECT_THAT(text, HasSubstr("Measurement uncertainty of the angular position deviation: U = " +
                                u + "″, k = 2"))
        << "u_c = " << uc;
    EXPECT_THAT(text, HasSubstr("SN 4711-B"));
    EXPECT_THAT(text, HasSubstr("S-2024-0117"));
    EXPECT_THAT(text, HasSubstr("RLG-90 goniometer"));
    EXPECT_THAT(text, HasSubstr("LT-300"));
    EXPECT_THAT(text, HasSubstr("19.8 °C to 20.4 °C"));
    EXPECT_THAT(text, HasSubstr("Calibration certificate — optical gyro goniometer"));
    EXPECT_THAT(text, HasSubstr("Uncertainty budget"));
    EXPECT_THAT(text, HasSubstr("u(θψ)"));
    EXPECT_THAT(text, HasSubstr("Zero drift: gyro readings"));
    EXPECT_THAT(text, HasSubstr("Pointing consistency: change against"));
    EXPECT_THAT(text, HasSubstr("page 3 of 6"));
    EXPECT_THAT(text, HasSubstr("page 6 of 6"));
    // Nothing is drawn below the footer: the flags continue on page 4, after its header.
    // The flags are listed one by one under their heading, the method's notes apart.
    const auto flags = text.find("Deviations and flags");
    ASSERT_NE(flags, std::string::npos);
    EXPECT_NE(text.find("Notes the method itself causes:", flags), std::string::npos);
    EXPECT_NE(text.find("reading taken late", flags), std::string::npos);
    EXPECT_THAT(text, HasSubstr("Monte Carlo (JCGM 101)"));

    expect_renders(pdf, 6, dir.path());
}

// Issue 30 item 2: the station key's fingerprint from the input, in zh and en, with page 1's
// identity fields on page 1; none without one.
TEST(CertificatePdf, CarriesTheStationKeysFingerprintInBothLanguages) {
    REQUIRE_POPPLER();
    const test::TempDir dir;
    const fs::path pdf = dir.path() / "certificate.pdf";
    CertificateInput in = example_input();
    in.identity.station_key_fingerprint = std::string(56, '0') + "deadbeef";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    const std::string text = pdf_text(pdf);
    // On page 1: before the text of page 2's header.
    const auto page2 = text.find("page 2 of");
    EXPECT_LT(text.find("Record signed with station key"), page2);
    EXPECT_THAT(text, HasSubstr("SHA256:00000000 00000000"));
    EXPECT_THAT(text, HasSubstr("deadbeef"));
    in.language = Language::zh_en;
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    EXPECT_THAT(pdf_text(pdf), HasSubstr("记录以测量站密钥签名 Record signed with station key"));
    in.identity.station_key_fingerprint.clear();
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    EXPECT_THAT(pdf_text(pdf), Not(HasSubstr("Record signed with station key")));
}

TEST(CertificatePdf, WithoutRawReadingsOnlyThePlotsOfTheResultRemain) {
    REQUIRE_POPPLER();
    const test::TempDir dir;
    const fs::path pdf = dir.path() / "c.pdf";
    CertificateInput in = example_input();
    in.raw = nullptr;  // E, R, Cv and Cg come from the result; Bs's readings need the raw data
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    // Pages 1–4 as in the full campaign, then E, R, Cv on one page and Cg on the next.
    EXPECT_EQ(pdf_pages(pdf), 6);
    const std::string text = pdf_text(pdf);
    EXPECT_THAT(text, HasSubstr("Repeatability Rᵢ per calibration point"));
    EXPECT_THAT(text, HasSubstr("Rate consistency"));
    EXPECT_THAT(text, HasSubstr("Pointing consistency"));
    EXPECT_THAT(text, Not(HasSubstr("Zero drift: gyro readings")));
    expect_renders(pdf, 6, dir.path());
}

TEST(CertificatePdf, AbsentItemsSayNotMeasuredAndNoPlotPageIsMade) {
    REQUIRE_POPPLER();
    const test::TempDir dir;
    // Two K runs only: K and Kl, nothing else; no uncertainty.
    const analysis::RawDataSet raw = analysis::parse_raw_csv(
        "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n"
        "K,1,60,up,60,3,60,166000,\n"
        "K,1,60,up,120,4,120,332010,\n",
        "k-only.csv");
    const analysis::AnalysisResult result =
        analysis::analyze(raw, analysis::default_station_inputs());
    CertificateInput in;
    in.identity.session_id = "k-only";
    in.language = Language::en;
    in.result = &result;
    in.raw = &raw;
    const fs::path pdf = dir.path() / "c.pdf";
    ASSERT_TRUE(write_certificate_pdf(in, pdf).ok());
    // The results page, then the budget page: no plot page.
    EXPECT_EQ(pdf_pages(pdf), 2);
    const std::string text = pdf_text(pdf);
    EXPECT_THAT(text, HasSubstr("not measured"));
    EXPECT_THAT(text, HasSubstr("not evaluated"));
    EXPECT_THAT(text, HasSubstr("not recorded"));  // no conditions given
    expect_renders(pdf, 2, dir.path());
}

TEST(CertificatePdf, MissingDirectoryIsAnIoErrorAndLeavesNothing) {
    const test::TempDir dir;
    const fs::path pdf = dir.path() / "no-such-dir" / "certificate.pdf";
    const auto r = write_certificate_pdf(example_input(), pdf);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_THAT(r.error().message, HasSubstr("certificate.pdf"));
    EXPECT_FALSE(fs::exists(pdf));
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(CertificatePdf, FailedRenameRemovesTheTemporaryAndKeepsWhatWasThere) {
    // The target is a non-empty directory: drawing and writing the temporary succeed, the
    // rename over it fails (even as root, unlike a read-only directory).
    const test::TempDir dir;
    const fs::path target = dir.path() / "certificate.pdf";
    fs::create_directory(target);
    dir.write("certificate.pdf/keep", "x");
    const auto r = write_certificate_pdf(example_input(), target);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::io);
    EXPECT_FALSE(fs::exists(dir.path() / ".certificate.pdf.tmp"));
    EXPECT_TRUE(fs::is_directory(target));
    EXPECT_TRUE(fs::exists(target / "keep"));
}

TEST(CertificatePdf, NoResultIsRefused) {
    const test::TempDir dir;
    CertificateInput in;
    const auto r = write_certificate_pdf(in, dir.path() / "c.pdf");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::invalid_state);
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace gyrocal::report
