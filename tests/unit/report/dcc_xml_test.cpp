// The Digital Calibration Certificate, checked from outside: every document is validated
// against the DCC 3.2.1 schema with xmllint, offline (the copies in data/dcc and their
// catalog), and read back with libxml2's XPath to check the values against this test's own
// input.

#include "gyrocal/report/dcc_xml.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "dcc_support.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/dcc_signature.hpp"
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

using Outcome = test::ToolRun;
using test::quoted;
const auto shell = test::run_tool;

std::string read_file(const fs::path& p) {
    std::string bytes(static_cast<std::size_t>(fs::file_size(p)), '\0');
    std::ifstream in(p, std::ios::binary);
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
}

using test::XPathDoc;

Outcome validate(const std::string& xml, const fs::path& dir) {
    return test::validate_dcc(xml, dir);
}

// The quantity of the result whose English name is `en`.
std::string quantity(const std::string& en) {
    return "//dcc:results/dcc:result[dcc:name/dcc:content[@lang='en']='" + en +
           "']/dcc:data/dcc:quantity/si:real";
}

// Rounds x > 0 up to two significant digits, independently of metrology::round_up_significant
// (as certificate_pdf_test does): 0.2808 → 0.29.
double round_up_two_digits(double x) {
    const int e = static_cast<int>(std::floor(std::log10(x)));
    const double quantum = std::pow(10.0, e - 1);
    return std::ceil(x / quantum * (1.0 - 1e-12)) * quantum;
}

struct Example {
    analysis::RawDataSet raw;
    analysis::AnalysisResult result;       // the bundled station: no limits
    analysis::AnalysisResult with_limits;  // E ±1″, Cv and Cg at most 0.01 %: conformity
};

const Example& example() {
    static const Example ex = [] {
        Example e;
        e.raw = analysis::read_raw_csv(kData);
        auto station = station::load_station(kStation).inputs;
        e.result = analysis::analyze(e.raw, station);
        station.mpe_e_arcsec = 1.0;
        station.max_cv_percent = 0.01;
        station.max_cg_percent = 0.01;
        e.with_limits = analysis::analyze(e.raw, station);
        return e;
    }();
    return ex;
}

// (a) A full draft, both languages, every item.
CertificateInput draft_input() {
    CertificateInput in;
    in.language = Language::zh_en;
    in.laboratory.name = "Example Metrology Lab";
    in.laboratory.address = "12 Test Road, Beijing";
    in.laboratory.accreditation = "CNAS L0000 (ISO/IEC 17025)";
    in.customer = {"Gyro Works Co.", "3 Factory Street, Xi'an"};
    in.identity.session_id = "S-2024-0117";
    in.identity.instrument_manufacturer = "RLG Instruments";
    in.identity.instrument_model = "RLG-90";
    in.identity.instrument_serial = "SN 4711-B";
    in.identity.station_name = "example lab, bay 2";
    in.identity.place = "bay 2";
    in.identity.operator_name = "A. Operator";
    in.identity.date = "2024-05-17";
    in.identity.calibration_first = "2024-05-16";
    in.identity.calibration_last = "2024-05-17";
    in.identity.procedure = "full.yaml";
    in.identity.procedure_hash = "sha256:0123abcd";
    in.identity.raw_sha256 = std::string(64, 'a');
    in.identity.software = "gyrocal 0.3.0";
    in.conditions = {19.8, 20.4, 41.0, 47.5};
    in.standards = {{"turntable", "precision low-speed turntable (clause 6.1)", "ACME", "LT-300",
                     "T-0042", "CNAS 2024-118", "NIM", "2025-03-31"},
                    {"environment", "environment sensor (clause 6.2)", "Vaisala", "HMT330", "E-17",
                     "CAL-9-17", "Beijing Institute", "2025-01-15"}};
    in.result = &example().result;
    in.raw = &example().raw;
    return in;
}

// (b) Issued, English only, with the limits' conformity statements, an override and a
// correction; the example campaign raises flags of its own.
CertificateInput issued_input() {
    CertificateInput in = draft_input();
    in.language = Language::en;
    in.result = &example().with_limits;
    in.status.issued = true;
    in.status.number = "GC-2024-0042";
    in.status.issue_date = "2024-05-20";
    in.status.signatory = {"B. Signer", "technical manager"};
    in.status.replaces = "GC-2024-0017";
    in.status.correction = "amendment";
    in.status.correction_reason = "the customer's address was wrong";
    in.overrides = {{"turntable ACME LT-300 serial T-0042 was due 2024-05-01",
                     "recalibration booked; the standard's check on 2024-05-10 was within MPE",
                     "A. Operator"}};
    return in;
}

std::vector<std::uint8_t> pdf_of(const CertificateInput& in, const fs::path& dir) {
    const fs::path pdf = dir / "certificate.pdf";
    const auto written = write_certificate_pdf(in, pdf);
    EXPECT_TRUE(written.ok()) << written.error().describe();
    const std::string bytes = read_file(pdf);
    return {bytes.begin(), bytes.end()};
}

TEST(DccXml, FullDraftValidatesAndStatesEveryItem) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    const CertificateInput in = draft_input();
    const auto& r = *in.result;
    ASSERT_TRUE(r.k && r.k->result.linearity_percent && r.bs && r.e && r.r && r.cv && r.cg &&
                r.uncertainty);
    const auto pdf = pdf_of(in, dir.path());
    ASSERT_FALSE(pdf.empty());

    const std::string xml = dcc_xml(in, pdf);
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    EXPECT_THAT(v.output, HasSubstr("validates"));

    const XPathDoc doc(xml);
    ASSERT_TRUE(doc.ok());
    EXPECT_EQ(doc.one("/dcc:digitalCalibrationCertificate/@schemaVersion"), "3.2.1");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:uniqueIdentifier"), "draft-S-2024-0117");
    EXPECT_EQ(doc.all("//dcc:coreData/dcc:usedLangCodeISO639_1"),
              (std::vector<std::string>{"zh", "en"}));
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:mandatoryLangCodeISO639_1"), "zh");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:countryCodeISO3166_1"), "CN");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:beginPerformanceDate"), "2024-05-16");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:endPerformanceDate"), "2024-05-17");
    EXPECT_EQ(doc.count("//dcc:coreData/dcc:issueDate"), 0U);
    EXPECT_EQ(doc.count("//dcc:coreData/dcc:identifications/dcc:identification[dcc:value="
                        "'S-2024-0117']"),
              1U);
    EXPECT_EQ(doc.one("//dcc:items/dcc:item/dcc:name/dcc:content[@lang='zh']"), "光学陀螺测角仪");
    EXPECT_EQ(doc.one("//dcc:items/dcc:item/dcc:name/dcc:content[@lang='en']"),
              "optical gyro goniometer");
    EXPECT_EQ(doc.one("//dcc:items/dcc:item/dcc:model"), "RLG-90");
    EXPECT_EQ(doc.one("//dcc:items/dcc:item/dcc:identifications/dcc:identification/dcc:value"),
              "SN 4711-B");
    EXPECT_EQ(doc.one("//dcc:dccSoftware/dcc:software/dcc:release"), "0.3.0");
    EXPECT_EQ(doc.one("//dcc:calibrationLaboratory/dcc:calibrationLaboratoryCode"),
              "CNAS L0000 (ISO/IEC 17025)");
    EXPECT_EQ(doc.one("//dcc:customer/dcc:location/dcc:further/dcc:content"),
              "3 Factory Street, Xi'an");
    // A draft says so and is not valid.
    EXPECT_EQ(doc.one("//dcc:statement[dcc:name/dcc:content[@lang='en']='draft']/dcc:valid"),
              "false");
    EXPECT_EQ(doc.count("//dcc:statement/dcc:norm[contains(., 'JJF XXX')]"), 2U);  // zh, en
    EXPECT_EQ(doc.count("//dcc:usedMethod/dcc:norm[.='JCGM 101:2008']"), 1U);

    // E as measured, in arcseconds; U = 2·u_c rounded up to two digits, k = 2, p = 0.95.
    const std::string e = quantity("angular position deviation E");
    EXPECT_EQ(std::stod(doc.one(e + "/si:value")), r.e->result.e.arcsec());
    EXPECT_EQ(doc.one(e + "/si:unit"), "\\arcsecond");
    EXPECT_NEAR(std::stod(doc.one(e + "/si:expandedUnc/si:uncertainty")),
                round_up_two_digits(2.0 * r.uncertainty->expanded.uc), 1e-12);
    EXPECT_EQ(doc.one(e + "/si:expandedUnc/si:coverageFactor"), "2");
    EXPECT_EQ(doc.one(e + "/si:expandedUnc/si:coverageProbability"), "0.95");

    // The other items, each in its D-SI unit.
    const std::string k = quantity("scale factor K");
    EXPECT_EQ(std::stod(doc.one(k + "/si:value")), r.k->result.k);
    EXPECT_EQ(doc.one(k + "/si:unit"), "\\degree\\tothe{-1}");
    EXPECT_EQ(std::stod(doc.one(quantity("scale-factor linearity Kl") + "/si:value")),
              *r.k->result.linearity_percent);
    EXPECT_EQ(doc.one(quantity("scale-factor linearity Kl") + "/si:unit"), "\\percent");
    // Bs in °/h: the result's °/s × 3600.
    EXPECT_NEAR(std::stod(doc.one(quantity("zero drift Bs") + "/si:value")),
                r.bs->bs.deg_s() * 3600.0, 1e-12 * std::fabs(r.bs->bs.deg_s() * 3600.0));
    EXPECT_EQ(doc.one(quantity("zero drift Bs") + "/si:unit"), "\\degree\\hour\\tothe{-1}");
    EXPECT_EQ(std::stod(doc.one(quantity("angular position repeatability R") + "/si:value")),
              r.r->r.arcsec());
    EXPECT_EQ(doc.one(quantity("angular position repeatability R") + "/si:unit"), "\\arcsecond");
    EXPECT_EQ(std::stod(doc.one(quantity("rate consistency Cv") + "/si:value")), r.cv->value());
    EXPECT_EQ(doc.one(quantity("rate consistency Cv") + "/si:unit"), "\\percent");
    // Cv's U as the PDF states it: k·u rounded up to two significant digits.
    ASSERT_TRUE(r.cv->u_percent);
    EXPECT_NEAR(
        std::stod(doc.one(quantity("rate consistency Cv") + "/si:expandedUnc/si:uncertainty")),
        round_up_two_digits(r.cv->k * *r.cv->u_percent), 1e-15);
    EXPECT_EQ(std::stod(doc.one(quantity("pointing consistency Cg") + "/si:value")), r.cg->value());
    EXPECT_EQ(doc.one(quantity("pointing consistency Cg") + "/si:unit"), "\\percent");

    // Eᵢ per point, one value for each point of the sequence.
    const auto ei = doc.one(
        "//dcc:result[dcc:name/dcc:content[@lang='en']='angular position deviation Ei at each "
        "point']//dcc:quantity[dcc:name/dcc:content[@lang='en']='Ei']/si:realListXMLList/"
        "si:valueXMLList");
    std::vector<std::string> values;
    for (std::size_t at = 0; at < ei.size();) {
        const auto end = std::min(ei.find(' ', at), ei.size());
        values.push_back(ei.substr(at, end - at));
        at = end + 1;
    }
    ASSERT_EQ(values.size(), r.e->result.points.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        EXPECT_EQ(std::stod(values[i]), r.e->result.points[i].deviation.arcsec()) << i;
    }

    // Conditions, from the input's 19.8–20.4 °C and 41.0–47.5 %.
    const std::string t =
        "//dcc:influenceCondition[dcc:name/dcc:content[@lang='en']='ambient temperature']";
    EXPECT_EQ(doc.one(t + "//dcc:quantity[dcc:name/dcc:content[@lang='en']='minimum']/si:real/"
                          "si:value"),
              "19.8");
    EXPECT_EQ(doc.one(t + "//dcc:quantity[dcc:name/dcc:content[@lang='en']='maximum']/si:real/"
                          "si:value"),
              "20.4");
    EXPECT_EQ(doc.all(t + "//si:unit"),
              (std::vector<std::string>{"\\degreeCelsius", "\\degreeCelsius"}));
    const std::string h =
        "//dcc:influenceCondition[dcc:name/dcc:content[@lang='en']='relative humidity']";
    EXPECT_EQ(doc.all(h + "//si:value"), (std::vector<std::string>{"41", "47.5"}));
    EXPECT_EQ(doc.all(h + "//si:unit"), (std::vector<std::string>{"\\percent", "\\percent"}));

    // The standards: serial, certificate number and due date.
    EXPECT_EQ(doc.count("//dcc:measuringEquipments/dcc:measuringEquipment"), 2U);
    const std::string turntable =
        "//dcc:measuringEquipment[dcc:model='LT-300']/dcc:identifications/dcc:identification/"
        "dcc:value";
    EXPECT_EQ(doc.all(turntable),
              (std::vector<std::string>{"T-0042", "CNAS 2024-118", "2025-03-31"}));

    // The PDF, base64, decodes (by coreutils' base64) to the same bytes.
    EXPECT_EQ(doc.one("/dcc:digitalCalibrationCertificate/dcc:document/dcc:fileName"),
              "certificate.pdf");
    EXPECT_EQ(doc.one("/dcc:digitalCalibrationCertificate/dcc:document/dcc:mimeType"),
              "application/pdf");
    const fs::path b64 = dir.path() / "pdf.b64";
    std::ofstream(b64) << doc.one(
        "/dcc:digitalCalibrationCertificate/dcc:document/"
        "dcc:dataBase64");
    const fs::path decoded = dir.path() / "decoded.pdf";
    ASSERT_EQ(shell("base64 -d " + quoted(b64) + " > " + quoted(decoded)).status, 0);
    const std::string back = read_file(decoded);
    EXPECT_EQ(back.size(), pdf.size());
    EXPECT_TRUE(back == std::string(pdf.begin(), pdf.end()));

    // The same input gives the same bytes.
    EXPECT_EQ(dcc_xml(in, pdf), xml);
}

TEST(DccXml, IssuedCorrectionWithOverrideFlagsAndConformityValidates) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    const CertificateInput in = issued_input();
    const auto& r = *in.result;
    ASSERT_FALSE(r.flags.empty());
    ASSERT_FALSE(r.conformity.empty());
    const std::vector<std::uint8_t> pdf = {'%', 'P', 'D', 'F', 0x00, 0xff, 0x80, '\n'};

    const std::string xml = dcc_xml(in, pdf);
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;

    const XPathDoc doc(xml);
    ASSERT_TRUE(doc.ok());
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:uniqueIdentifier"), "GC-2024-0042");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:issueDate"), "2024-05-20");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:usedLangCodeISO639_1"), "en");
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:mandatoryLangCodeISO639_1"), "en");
    EXPECT_EQ(doc.count("//*[@lang='zh']"), 0U);
    EXPECT_EQ(doc.one("//dcc:reportAmendedSubstituted/dcc:typeOfChange"), "amended");
    EXPECT_EQ(doc.one("//dcc:reportAmendedSubstituted/dcc:replacedUniqueIdentifier"),
              "GC-2024-0017");
    EXPECT_EQ(doc.one("//dcc:statement[dcc:name/dcc:content='correction']/dcc:declaration/"
                      "dcc:content"),
              "replaces GC-2024-0017 (amendment): the customer's address was wrong");
    EXPECT_THAT(doc.one("//dcc:statement[dcc:name/dcc:content='override']/dcc:declaration/"
                        "dcc:content"),
                HasSubstr("recalibration booked"));
    EXPECT_EQ(doc.one("//dcc:statement[dcc:name/dcc:content='issue']/dcc:valid"), "true");
    EXPECT_EQ(doc.count("//dcc:statement[dcc:name/dcc:content='draft']"), 0U);
    EXPECT_EQ(doc.one("//dcc:respPerson[dcc:mainSigner='true']/dcc:person/dcc:name/dcc:content"),
              "B. Signer");
    EXPECT_EQ(doc.one("//dcc:respPerson[dcc:mainSigner='true']/dcc:role"), "technical manager");
    EXPECT_EQ(doc.one("//dcc:respPerson[dcc:role='operator']/dcc:person/dcc:name/dcc:content"),
              "A. Operator");
    EXPECT_EQ(doc.count("//dcc:statement/dcc:conformity"), r.conformity.size());
    // Each flag, a deviation or a note the method causes (issue 23.5).
    EXPECT_EQ(doc.count("//dcc:measurementMetaData/dcc:metaData[starts-with(dcc:name/"
                        "dcc:content, 'deviation ') or starts-with(dcc:name/dcc:content, "
                        "'note of the method ')]"),
              r.flags.size());
    EXPECT_EQ(doc.one("//dcc:document/dcc:dataBase64"), "JVBERgD/gAo=");  // RFC 4648 by hand
}

// When the GUM interval fails its validation, U is the Monte Carlo's symmetric interval, which
// has no coverage factor: E carries it as an si:coverageInterval about E.
TEST(DccXml, AUFromTheMonteCarloIsACoverageInterval) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    analysis::AnalysisResult result = example().result;
    ASSERT_TRUE(result.uncertainty && result.uncertainty->monte_carlo);
    result.uncertainty->u_from_monte_carlo = true;
    result.uncertainty->u_reported = 0.25;
    // The result value every output renders says the same (issue 23.1).
    for (auto& item : result.results.items) {
        if (item.id() == results::ItemId::E) {
            item.uncertainty->source = results::UncertaintySource::monte_carlo;
            item.uncertainty->expanded = 0.25;
            item.uncertainty->probability = 0.95;
            item.uncertainty->standard = result.uncertainty->monte_carlo->standard_uncertainty;
        }
    }
    CertificateInput in = draft_input();
    in.result = &result;

    const std::string xml = dcc_xml(in, {});
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    const XPathDoc doc(xml);
    const std::string e = quantity("angular position deviation E");
    const double e_arcsec = result.e->result.e.arcsec();
    EXPECT_EQ(doc.count(e + "/si:expandedUnc"), 0U);
    EXPECT_NEAR(std::stod(doc.one(e + "/si:coverageInterval/si:intervalMin")), e_arcsec - 0.25,
                1e-12);
    EXPECT_NEAR(std::stod(doc.one(e + "/si:coverageInterval/si:intervalMax")), e_arcsec + 0.25,
                1e-12);
    EXPECT_EQ(std::stod(doc.one(e + "/si:coverageInterval/si:standardUnc")),
              result.uncertainty->monte_carlo->standard_uncertainty);
    EXPECT_EQ(doc.one(e + "/si:coverageInterval/si:coverageProbability"), "0.95");
    // The per-point list then carries no U either.
    EXPECT_EQ(doc.count("//si:expandedUncXMLList"), 0U);
}

TEST(DccXml, AnItemNotMeasuredIsLeftOut) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    // Two K runs only: K and Kl, nothing else, no uncertainty (certificate_pdf_test's data).
    const analysis::RawDataSet raw = analysis::parse_raw_csv(
        "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg\n"
        "K,1,60,up,60,3,60,166000,\n"
        "K,1,60,up,120,4,120,332010,\n",
        "k-only.csv");
    const analysis::AnalysisResult result =
        analysis::analyze(raw, analysis::default_station_inputs());
    CertificateInput in;
    in.language = Language::zh;
    in.identity.session_id = "k-only";
    in.identity.calibration_first = "2024-05-16";
    in.identity.calibration_last = "2024-05-16";
    in.result = &result;

    const std::string xml = dcc_xml(in, {});
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    const XPathDoc doc(xml);
    EXPECT_EQ(doc.all("//dcc:results/dcc:result/dcc:name/dcc:content"),
              (std::vector<std::string>{"标度因数 K", "标度因数线性度 Kl"}));  // clause 5's terms
    // K = mean of Cᵢ/θᵢ = (166000/60 + 332010/120) / 2 = (2766.6667 + 2766.75) / 2.
    EXPECT_NEAR(std::stod(doc.one("//si:real[si:label='K']/si:value")),
                (166000.0 / 60.0 + 332010.0 / 120.0) / 2.0, 1e-9);
    // Each item with the uncertainty the result value gives it (K: its count resolution).
    std::size_t with_u = 0;
    for (const auto& item : result.results.items) {
        with_u += item.value && item.uncertainty ? 1U : 0U;
    }
    EXPECT_EQ(doc.count("//si:expandedUnc"), with_u);
    EXPECT_EQ(doc.count("//si:real[si:label='K']/si:expandedUnc"), 1U);
    EXPECT_EQ(doc.count("//dcc:influenceConditions"), 0U);  // none recorded
    EXPECT_EQ(doc.count("//dcc:measuringEquipments"), 0U);
    EXPECT_EQ(doc.count("//dcc:document"), 0U);  // no PDF given
    EXPECT_EQ(doc.all("//dcc:coreData/dcc:usedLangCodeISO639_1"), (std::vector<std::string>{"zh"}));
}

TEST(DccXml, MarkupInTextIsEscapedAndStillValidates) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    CertificateInput in = draft_input();
    in.customer.name = "ACME <&\"> 'Gyros' & Sons";
    in.customer.address = "line 1\n\tline 2\r\nline 3";  // tab, LF and CR are text
    in.laboratory.name = "]]> <!-- not a comment -->";
    const std::string xml = dcc_xml(in, {});
    EXPECT_THAT(xml, HasSubstr("ACME &lt;&amp;&quot;&gt; &apos;Gyros&apos; &amp; Sons"));
    EXPECT_THAT(xml, Not(HasSubstr("<&")));
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    const XPathDoc doc(xml);
    EXPECT_EQ(doc.one("//dcc:customer/dcc:name/dcc:content"), in.customer.name);
    EXPECT_EQ(doc.one("//dcc:customer/dcc:location/dcc:further/dcc:content"), in.customer.address);
    EXPECT_EQ(doc.one("//dcc:calibrationLaboratory/dcc:contact/dcc:name/dcc:content"),
              in.laboratory.name);
}

// Hostile text is refused, naming the field and the byte, never passed on or altered.
TEST(DccXml, InvalidUtf8AndControlCharactersAreRefused) {
    const struct {
        std::string text;
        std::string says;
    } cases[] = {
        {std::string{"Gyro\0Works", 10}, "byte 4: a control character (U+0000)"},
        {"Gyro\x01Works", "byte 4: a control character (U+0001)"},
        {"Gyro\x1b[31mWorks", "byte 4: a control character (U+001B)"},
        {"Gyro\xc2\x85Works", "byte 4: a control character (U+0085)"},
        {"Gyro\xffWorks", "byte 4: not UTF-8 (0xFF: a malformed"},
        {"Gyro\xe5\x8c", "byte 4: not UTF-8 (0xE5: a malformed"},
        {"Gyro\xe5(Works", "byte 4: not UTF-8 (0xE5: a malformed"},
        {"Gyro\xc0\xafWorks", "byte 4: not UTF-8 (0xC0: a malformed, overlong"},
        {"Gyro\xed\xa0\x80Works", "byte 4: not UTF-8 (0xED: a malformed, overlong or surrogate"},
        // The noncharacters (Unicode 15 §23.7): U+FFFE, U+FDD0 and a plane's last, U+1FFFF.
        {"Gyro\xef\xbf\xbe", "byte 4: U+FFFE, a noncharacter, which XML cannot carry"},
        {"Gyro\xef\xb7\x90", "byte 4: U+FDD0, a noncharacter"},
        {"Gyro\xf0\x9f\xbf\xbf", "byte 4: U+1FFFF, a noncharacter"},
    };
    for (const auto& c : cases) {
        CertificateInput in = draft_input();
        in.customer.name = c.text;
        try {
            (void)dcc_xml(in, {});
            ADD_FAILURE() << "accepted " << c.says;
        } catch (const DccError& e) {
            EXPECT_EQ(e.field(), "customer.name");
            EXPECT_THAT(e.what(), HasSubstr("DCC: customer.name: " + c.says));
        }
    }
    // Chinese (3-byte) and a 4-byte character are text.
    CertificateInput in = draft_input();
    in.customer.name = "陀螺仪厂 𝔾";
    EXPECT_NO_THROW((void)dcc_xml(in, {}));
}

TEST(DccXml, BadDatesAnIssuedCertificateWithoutNumberAndNoResultAreRefused) {
    CertificateInput in = draft_input();
    in.identity.calibration_first = "2024-02-30";
    EXPECT_THROW(
        {
            try {
                (void)dcc_xml(in, {});
            } catch (const DccError& e) {
                EXPECT_EQ(e.field(), "identity.calibration_first");
                EXPECT_THAT(e.what(), HasSubstr("is not a date YYYY-MM-DD"));
                throw;
            }
        },
        DccError);
    in = issued_input();
    in.status.number = " ";
    EXPECT_THROW((void)dcc_xml(in, {}), DccError);
    in = issued_input();
    in.status.correction = "fix";
    EXPECT_THROW((void)dcc_xml(in, {}), DccError);
    in.result = nullptr;
    EXPECT_THROW((void)dcc_xml(in, {}), DccError);
}

// Issue 30 item 2: the station key's fingerprint, from the certificate's input, is an
// identification of the core data, grouped as `gyrocal key show` prints it, and the document
// still validates; without one, nothing is said of a key.
TEST(DccXml, TheStationKeysFingerprintIsAnIdentificationAndStillValidates) {
    REQUIRE_XMLLINT();
    const test::TempDir dir;
    CertificateInput in = issued_input();
    in.identity.station_key_fingerprint =
        "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef";
    const std::string xml = dcc_xml(in, pdf_of(in, dir.path()));
    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    const XPathDoc doc(xml);
    ASSERT_TRUE(doc.ok());
    // Written out by hand: eight groups of eight digits after "SHA256:".
    const std::string grouped =
        "SHA256:01234567 89abcdef 01234567 89abcdef 01234567 89abcdef 01234567 89abcdef";
    EXPECT_EQ(doc.one("//dcc:coreData/dcc:identifications/dcc:identification[dcc:value='" +
                      grouped + "']/dcc:issuer"),
              "calibrationLaboratory");
    EXPECT_EQ(doc.count("//dcc:coreData//dcc:identification[starts-with(dcc:name/dcc:content, "
                        "'Record signed with station key')]"),
              1U);
    in.identity.station_key_fingerprint.clear();
    const XPathDoc without(dcc_xml(in, {}));
    EXPECT_EQ(without.count("//dcc:identification[starts-with(dcc:value, 'SHA256:')]"), 0U);
}

// Issue 30 item 3: the issued DCC signed with the laboratory's key (enveloped XMLDSig through
// libxmlsec1) verifies with the xmlsec1 tool and with verify_dcc, both refuse it after one digit
// of a si:value is changed, and it still validates against the DCC schema.
TEST(DccSignature, TheIssuedDccVerifiesWithXmlsec1AndIsRefusedAfterAOneByteChange) {
    REQUIRE_XMLLINT();
    ASSERT_EQ(test::run_tool("command -v xmlsec1").status, 0) << "xmlsec1 not found";
    const test::TempDir dir;
    const fs::path key = dir.path() / "dcc-key.pem";
    const fs::path cert = dir.path() / "dcc-key.crt";
    ASSERT_TRUE(create_dcc_key(key, cert, "Example Calibration Laboratory DCC").ok());
    EXPECT_FALSE(create_dcc_key(key, cert, "again").ok());  // never overwritten
    const CertificateInput in = issued_input();
    const auto signed_xml = sign_dcc(dcc_xml(in, pdf_of(in, dir.path())), key, cert);
    ASSERT_TRUE(signed_xml.ok()) << signed_xml.error().describe();
    const std::string& xml = signed_xml.value();

    const Outcome v = validate(xml, dir.path());
    ASSERT_EQ(v.status, 0) << v.output;
    const XPathDoc doc(xml);
    ASSERT_TRUE(doc.ok());
    // Where dcc.xsd puts it: the root's last child, after dcc:document.
    EXPECT_EQ(doc.count("/dcc:digitalCalibrationCertificate/*[last()][self::ds:Signature]"), 1U);
    EXPECT_EQ(doc.one("//ds:SignatureMethod/@Algorithm"),
              "http://www.w3.org/2001/04/xmldsig-more#rsa-sha256");
    EXPECT_EQ(doc.one("//ds:CanonicalizationMethod/@Algorithm"),
              "http://www.w3.org/2001/10/xml-exc-c14n#");
    EXPECT_EQ(doc.all("//ds:Reference[@URI='']/ds:Transforms/ds:Transform/@Algorithm"),
              (std::vector<std::string>{"http://www.w3.org/2000/09/xmldsig#enveloped-signature",
                                        "http://www.w3.org/2001/10/xml-exc-c14n#"}));
    EXPECT_EQ(doc.count("//ds:KeyInfo/ds:X509Data/ds:X509Certificate"), 1U);

    const fs::path file = dir.path() / "signed.xml";
    std::ofstream(file, std::ios::binary) << xml;
    const auto tool = [&](const fs::path& f) {
        return test::run_tool("xmlsec1 --verify --trusted-pem " + quoted(cert) + " " + quoted(f));
    };
    const Outcome ok = tool(file);
    EXPECT_EQ(ok.status, 0) << ok.output;
    const auto by_us = verify_dcc(xml, cert);
    ASSERT_TRUE(by_us.ok()) << by_us.error().describe();
    EXPECT_EQ(by_us.value().subject, "/CN=Example Calibration Laboratory DCC");
    EXPECT_TRUE(by_us.value().trusted_given);
    const auto embedded = verify_dcc(xml, std::nullopt);
    ASSERT_TRUE(embedded.ok()) << embedded.error().describe();
    EXPECT_FALSE(embedded.value().trusted_given);

    // One byte: the first digit of the first si:value, changed to another digit.
    std::string changed = xml;
    const auto at = changed.find("<si:value>");
    ASSERT_NE(at, std::string::npos);
    auto digit = changed.find_first_of("0123456789", at + 10);
    ASSERT_NE(digit, std::string::npos);
    changed[digit] = changed[digit] == '9' ? '8' : static_cast<char>(changed[digit] + 1);
    const fs::path bad = dir.path() / "changed.xml";
    std::ofstream(bad, std::ios::binary) << changed;
    EXPECT_NE(tool(bad).status, 0);
    const auto refused = verify_dcc(changed, cert);
    ASSERT_FALSE(refused.ok());
    EXPECT_THAT(refused.error().message, HasSubstr("signature fails"));
    EXPECT_FALSE(verify_dcc(changed, std::nullopt).ok());
    // A certificate that is not the signer's is not trusted.
    const fs::path other_key = dir.path() / "other.pem";
    const fs::path other = dir.path() / "other.crt";
    ASSERT_TRUE(create_dcc_key(other_key, other, "Someone Else").ok());
    EXPECT_FALSE(verify_dcc(xml, other).ok());
}

}  // namespace
}  // namespace gyrocal::report
