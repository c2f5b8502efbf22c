// What the certificate states, as an assessor reads it (issue 23.5), read back from outside:
// the PDF with pdftotext, the DCC validated against data/dcc and read with XPath. The figures
// are worked out here from the example campaign's raw.csv, not taken from the analysis.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dcc_support.hpp"
#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/dcc_xml.hpp"
#include "gyrocal/report/flag_text.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/station/station.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::report {
namespace {

namespace fs = std::filesystem;
using test::XPathDoc;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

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

StandardUsed standard(const char* role, const char* name, const char* serial, const char* cert) {
    StandardUsed s;
    s.role = role;
    s.name = name;
    s.serial = serial;
    s.certificate = cert;
    s.calibrated_by = "NIM";
    s.due = "2027-06-30";
    return s;
}

CertificateInput input(const analysis::AnalysisResult& result, Language language = Language::en) {
    CertificateInput in;
    in.language = language;
    in.laboratory.name = "Example Metrology Laboratory";
    in.identity.session_id = "S-2026-0099";
    in.identity.instrument_model = "RLG-90";
    in.identity.instrument_serial = "SN 4711-B";
    in.identity.date = "2026-12-21";
    in.identity.calibration_first = "2026-12-20";
    in.identity.calibration_last = "2026-12-21";
    in.standards = {standard("turntable", "low-speed turntable (clause 6.1)", "T-0042", "CT-1"),
                    standard("trigger", "trigger timer (clause 6.1)", "TRG-7", "CT-2"),
                    standard("environment", "environment sensor (clause 6.2)", "ENV-3", "CT-3")};
    in.result = &result;
    in.raw = &example().raw;
    return in;
}

// The certificate of `in` as text (every page, white space flattened) and its DCC, which
// must validate against the schema.
struct Made {
    std::string text;
    std::string xml;
};

Made make(const CertificateInput& in) {
    const test::TempDir dir;
    const auto pdf = render_certificate_pdf(in);
    EXPECT_TRUE(pdf.ok());
    const fs::path file = dir.path() / "certificate.pdf";
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(pdf.value().data()),
               static_cast<std::streamsize>(pdf.value().size()));
    Made m{test::pdf_text(file), dcc_xml(in, pdf.value())};
    const auto valid = test::validate_dcc(m.xml, dir.path());
    EXPECT_EQ(valid.status, 0) << valid.output;
    return m;
}

// The text from `from` up to (not including) the first of `to` after it.
std::string between(const std::string& text, const std::string& from, const std::string& to) {
    const auto a = text.find(from);
    if (a == std::string::npos) {
        ADD_FAILURE() << "no \"" << from << "\" in the certificate";
        return {};
    }
    const auto b = text.find(to, a + from.size());
    return text.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

std::string statement_xpath(const std::string& en) {
    return "//dcc:statements/dcc:statement[dcc:name/dcc:content[@lang='en']='" + en + "']";
}

TEST(CertificateStatements, NoRecalibrationIntervalUnlessAgreedWithTheCustomer) {
    REQUIRE_XMLLINT();
    const Made m = make(input(example().result));
    // 17025 7.8.4.3: none was agreed, so none is recommended (the old text said 12 months).
    EXPECT_THAT(m.text, Not(HasSubstr("ecalibration")));
    EXPECT_THAT(m.text, Not(HasSubstr("12 months")));
    XPathDoc x(m.xml);
    ASSERT_TRUE(x.ok());
    EXPECT_EQ(x.count(statement_xpath("recalibration interval")), 0U);
    EXPECT_EQ(x.count("//dcc:period"), 0U);
}

TEST(CertificateStatements, AnAgreedIntervalIsStatedInThePdfAndTheDcc) {
    REQUIRE_XMLLINT();
    for (const char* where : {"laboratory file", "session"}) {
        CertificateInput in = input(example().result);
        in.recalibration = RecalibrationAgreement{24, where};
        const Made m = make(in);
        EXPECT_THAT(m.text, HasSubstr("Recalibration interval, as agreed with the customer "
                                      "(recorded in the " +
                                      std::string{where} + "): 24 months."));
        XPathDoc x(m.xml);
        ASSERT_TRUE(x.ok());
        EXPECT_EQ(x.one(statement_xpath("recalibration interval") + "/dcc:period"), "P24M");
    }
}

TEST(CertificateStatements, TheLaboratoryFileCarriesTheAgreementAndEachStandardsChain) {
    const auto lab = station::parse_laboratory(R"(laboratory:
  name: Example Metrology Laboratory
  recalibration_interval_months: 18
traceability:
  trigger: "time interval: NIM's time and frequency standard, certificate T-77"
signatories:
  - { name: Li Wei, function: technical manager }
)",
                                               "lab.yaml");
    ASSERT_TRUE(lab.identity.recalibration_interval_months);
    EXPECT_EQ(*lab.identity.recalibration_interval_months, 18);
    EXPECT_EQ(lab.identity.traceability_trigger,
              "time interval: NIM's time and frequency standard, certificate T-77");
    EXPECT_TRUE(lab.identity.traceability_turntable.empty());
    // An interval of none or beyond ten years, and a role the station does not have, are
    // errors at the key.
    EXPECT_THROW(station::parse_laboratory(
                     "laboratory: { name: L, recalibration_interval_months: 0 }\n", "lab.yaml"),
                 InputError);
    EXPECT_THROW(station::parse_laboratory("laboratory: { name: L }\ntraceability: { gyro: x }\n",
                                           "lab.yaml"),
                 InputError);
}

TEST(CertificateStatements, EachStandardHasItsOwnTraceabilityChain) {
    REQUIRE_XMLLINT();
    CertificateInput in = input(example().result);
    in.laboratory.traceability_environment = "temperature: NIM's ITS-90 standard, certificate E-5";
    const Made m = make(in);
    const std::string table = between(m.text, "• low-speed turntable", "• trigger timer");
    const std::string timer = between(m.text, "• trigger timer", "• environment sensor");
    const std::string env = between(m.text, "• environment sensor", "Authorisation");
    // Only the turntable realises plane angle (JJG 2057); the timer is traced by time, the
    // sensor as the laboratory file says.
    EXPECT_THAT(table, HasSubstr("plane angle"));
    EXPECT_THAT(table, HasSubstr("JJG 2057"));
    EXPECT_THAT(table, HasSubstr("CT-1"));
    EXPECT_THAT(timer, HasSubstr("time and frequency"));
    EXPECT_THAT(timer, Not(HasSubstr("JJG 2057")));
    EXPECT_THAT(timer, Not(HasSubstr("plane angle")));
    EXPECT_THAT(env, HasSubstr("temperature: NIM's ITS-90 standard, certificate E-5"));
    EXPECT_THAT(env, Not(HasSubstr("JJG 2057")));

    XPathDoc x(m.xml);
    ASSERT_TRUE(x.ok());
    const auto chains =
        x.all(statement_xpath("traceability of a standard") + "/dcc:declaration/dcc:content");
    ASSERT_EQ(chains.size(), 3U);
    EXPECT_THAT(chains[0], HasSubstr("JJG 2057"));
    EXPECT_THAT(chains[1], Not(HasSubstr("JJG 2057")));
    EXPECT_THAT(chains[1], HasSubstr("time and frequency"));
    EXPECT_THAT(chains[2], HasSubstr("ITS-90"));
    EXPECT_EQ(x.one(statement_xpath("traceability of a standard") + "[2]/dcc:reference"), "CT-2");
}

// The late readings of the example campaign, worked out from raw.csv: E readings taken after
// Appendix A's 30 s at a rate whose full turn takes longer than 30 s.
struct Late {
    std::size_t slow = 0;   // at such a rate: the method's own timing
    std::size_t other = 0;  // at a rate that could have been read in time
    std::set<double> rates;
};

Late late_readings() {
    Late late;
    for (const auto& r : example().raw.readings) {
        if (r.item == analysis::Item::E && r.t_s && *r.t_s > 30.0) {
            if (360.0 / *r.rate_deg_s > 30.0) {
                ++late.slow;
                late.rates.insert(*r.rate_deg_s);
            } else {
                ++late.other;
            }
        }
    }
    return late;
}

TEST(CertificateStatements, PageOneSeparatesDeviationsFromTheNotesTheMethodCauses) {
    REQUIRE_XMLLINT();
    const Late late = late_readings();
    ASSERT_GT(late.slow, 0U);
    ASSERT_EQ(late.other, 0U);
    std::string rates;
    for (const double v : late.rates) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "%g", v);
        rates += (rates.empty() ? "" : ", ") + std::string{buf};
    }
    CertificateInput in = input(example().result);
    in.overrides.push_back({"turntable T-0042 was due 2026-12-01", "recalibration booked", "op"});
    const Made m = make(in);
    const std::string deviations =
        between(m.text, "Deviations from the method", "Notes the method itself causes");
    const std::string notes = between(m.text, "Notes the method itself causes", "Calibration ");
    // The override is a deviation; the late readings are not (7.6's rates make them so).
    EXPECT_THAT(deviations, HasSubstr("Override: turntable T-0042 was due 2026-12-01"));
    EXPECT_THAT(deviations, Not(HasSubstr("late")));
    EXPECT_THAT(notes, HasSubstr("At " + rates + " °/s (rates 7.6 prescribes)"));
    EXPECT_THAT(notes, HasSubstr(std::to_string(late.slow) + " readings came later"));
    // raw.csv's line numbers stay in results.json: none in either output.
    EXPECT_THAT(m.text, Not(HasSubstr("(line ")));
    EXPECT_THAT(m.text, Not(HasSubstr("raw.csv, line")));
    EXPECT_THAT(m.xml, Not(HasSubstr("(line ")));
    XPathDoc x(m.xml);
    ASSERT_TRUE(x.ok());
    EXPECT_EQ(x.count("//dcc:metaData[starts-with(dcc:name/dcc:content, 'note of the method "
                      "read_delay')]"),
              late.slow);
}

TEST(CertificateStatements, TheRotationBoundSaysNoMoveTookLonger) {
    REQUIRE_XMLLINT();
    analysis::AnalysisResult r = example().result;
    // The analysis's own words (analyze.cpp): the table's acceleration rules 7.4's bound out.
    r.flags.push_back({"rotation_bound",
                       "at 250, 300 deg/s the table's acceleration (120 deg/s^2) is below v/2, so "
                       "7.4's literal bound 2 s + θ/v cannot be met; the bound the procedure "
                       "declares applies there (the session's records state it)"});
    EXPECT_THAT(plain_flag(r.flags.back()).title_en, Not(HasSubstr("took longer")));
    const Made m = make(input(r));
    EXPECT_THAT(m.text, Not(HasSubstr("rotation took longer than its bound")));
    EXPECT_THAT(between(m.text, "Notes the method itself causes", "Calibration "),
                HasSubstr("At 250, 300 °/s the table's acceleration cannot meet 7.4's "
                          "rotation-time bound"));
}

// "0.123" → "0.12"; "-0.001" → "0.00" as the certificate writes a figure that rounds to zero.
std::string two_decimals(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", v);
    std::string s = buf;
    return s == "-0.00" ? "0.00" : s;
}

TEST(CertificateStatements, TheTwelvePointDeviationsAreTabulatedWithTheirRepeatability) {
    REQUIRE_XMLLINT();
    // From raw.csv: Eᵢ,ⱼ = M − S at 60 °/s pointing up; Eᵢ of the first repeat, Rᵢ the Bessel
    // standard deviation over the repeats (7.4, 7.5).
    std::map<double, std::map<int, double>> e;  // point → repeat → E″
    for (const auto& r : example().raw.readings) {
        if (r.item == analysis::Item::E && *r.rate_deg_s == 60.0 &&
            *r.pointing == metrology::Pointing::up) {
            e[*r.point_deg][*r.repeat] = (*r.gyro_deg - *r.table_deg) * 3600.0;
        }
    }
    ASSERT_EQ(e.size(), 12U);
    std::string points = "point / °";
    std::string e_row = "Eᵢ / ″";
    std::string r_row = "Rᵢ / ″";
    for (const auto& [point, repeats] : e) {
        char buf[16];
        std::snprintf(buf, sizeof buf, " %g", point);
        points += buf;
        e_row += " " + two_decimals(repeats.begin()->second);
        double mean = 0.0;
        for (const auto& [j, v] : repeats) {
            mean += v / static_cast<double>(repeats.size());
        }
        double ss = 0.0;
        for (const auto& [j, v] : repeats) {
            ss += (v - mean) * (v - mean);
        }
        r_row += " " + two_decimals(std::sqrt(ss / static_cast<double>(repeats.size() - 1)));
    }
    // U of the example is 0.xx″: Eᵢ and Rᵢ to its last digit, two decimals.
    ASSERT_LT(example().result.uncertainty->u_reported, 1.0);
    const Made m = make(input(example().result));
    EXPECT_THAT(m.text, HasSubstr(points + " " + e_row + " " + r_row));
}

TEST(CertificateStatements, NoPathOfTheStationsMachineInEitherOutput) {
    REQUIRE_XMLLINT();
    analysis::AnalysisResult r = example().result;
    r.station.source = "/srv/gyrocal/stations/bay-2.yaml";
    r.source = "/home/operator/sessions/S-2026-0099/raw.csv";
    r.flags.push_back({"frames_lost",
                       "/build/tree/procedures/clause7/position-deviation.yaml:29:11: reading 5: "
                       "2 gyro frame(s) lost in the DAQ's sequence during the reading"});
    r.records.push_back({"earth_rate_compensation",
                         "axis up: compensated as /var/lib/gyrocal/stations/bay-2.yaml says"});
    const Made m = make(input(r));
    for (const char* folder : {"/srv/", "/home/", "/build/", "/var/"}) {
        EXPECT_THAT(m.text, Not(HasSubstr(folder))) << folder;
        EXPECT_THAT(m.xml, Not(HasSubstr(folder))) << folder;
    }
    EXPECT_THAT(m.text, HasSubstr("station file: bay-2.yaml"));
    // The lost frames are a deviation, with the reading and the procedure's step.
    EXPECT_THAT(between(m.text, "Deviations from the method", "Notes the method itself causes"),
                HasSubstr("gyro data frames lost × 1 (readings 5)"));
}

TEST(CertificateStatements, NoTableHeaderBreaksInsideAWord) {
    for (const Language language : {Language::en, Language::zh_en}) {
        const Made m = make(input(example().result, language));
        for (const char* word : {"component", "distribution", "certificate, by"}) {
            EXPECT_THAT(m.text, HasSubstr(word)) << word << " (" << to_string(language) << ")";
        }
        EXPECT_THAT(m.text, Not(HasSubstr("componen t")));
        EXPECT_THAT(m.text, Not(HasSubstr("distributio n")));
    }
}

}  // namespace
}  // namespace gyrocal::report
