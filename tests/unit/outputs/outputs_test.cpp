#include "gyrocal/outputs/outputs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/api/sha256.hpp"
#include "text_lines.hpp"

namespace gyrocal::outputs {
namespace {

using Json = nlohmann::ordered_json;

using test::lines_of;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

const std::string kData = GYROCAL_TEST_DATA_DIR;

// The example campaign (tests/data/example-session.csv, 249 readings: 6 K, 15 Bs, 228 E) on
// the example station, as a finished session would hand it in.
struct Fixture {
    engine::Plan plan;
    station::Station station = station::load_station(kData + "/example-station.yaml");
    OutputsInput in;

    Fixture() {
        plan.procedure = "p";  // no files: the procedure text is empty
        in.plan = &plan;
        in.station = &station;
        in.identity.id = "S-0001";
        in.identity.instrument_model = "FOG-1";
        in.identity.instrument_serial = "SN42";
        in.identity.operator_name = "alice";
        in.identity.date = "2026-12-13";
        in.readings = analysis::read_raw_csv(kData + "/example-session.csv").readings;
        in.conditions.add(20.1, 45.0);
        in.conditions.add(20.3, 44.0);
        in.virtual_clock = true;
        in.station_time_s = 26444.0;
    }
};

Outputs make(const OutputsInput& in) {
    auto r = make_outputs(in);
    if (!r) {
        throw std::runtime_error(r.error().describe());
    }
    return std::move(r).value();
}

std::string as_text(const std::vector<std::uint8_t>& bytes) {
    return {bytes.begin(), bytes.end()};
}

TEST(SessionOutputs, TheSameReadingsGiveTheSameCertificateBytes) {
    Fixture f;
    const Outputs a = make(f.in);
    const Outputs b = make(f.in);
    ASSERT_GT(a.certificate_pdf.size(), 1000U);
    EXPECT_THAT(as_text(a.certificate_pdf), StartsWith("%PDF-"));
    EXPECT_TRUE(a.certificate_pdf == b.certificate_pdf)
        << a.certificate_pdf.size() << " and " << b.certificate_pdf.size() << " bytes";
    EXPECT_EQ(a.raw_csv, b.raw_csv);
    EXPECT_EQ(a.results_json, b.results_json);
}

// The value of the PDF's /CreationDate, without the optional "D:" prefix (cairo 1.16 writes
// none, later versions do).
std::string creation_date(const std::vector<std::uint8_t>& pdf) {
    const std::string text = as_text(pdf);
    const std::string key = "/CreationDate (";
    const auto at = text.find(key);
    if (at == std::string::npos) {
        return "(no /CreationDate)";
    }
    std::string value = text.substr(at + key.size(), text.find(')', at) - at - key.size());
    return value.rfind("D:", 0) == 0 ? value.substr(2) : value;
}

// ISO/IEC 17025 7.8.4.3: a recalibration interval only where it was agreed; the session's
// agreement before the laboratory file's (the DCC's statement carries it as an xs:duration).
TEST(SessionOutputs, TheRecalibrationIntervalIsTheAgreedOne) {
    Fixture f;
    EXPECT_THAT(make(f.in).certificate_xml, Not(HasSubstr("<dcc:period>")));
    const station::Laboratory lab = station::parse_laboratory(
        "laboratory: { name: L, recalibration_interval_months: 18 }\n", "lab.yaml");
    f.in.certificate.laboratory = &lab;
    EXPECT_THAT(make(f.in).certificate_xml, HasSubstr("<dcc:period>P18M</dcc:period>"));
    f.in.certificate.recalibration_interval_months = 6;
    const std::string xml = make(f.in).certificate_xml;
    EXPECT_THAT(xml, HasSubstr("<dcc:period>P6M</dcc:period>"));
    EXPECT_THAT(xml, HasSubstr("recorded in the session): 6 months."));
}

TEST(SessionOutputs, ThePdfCreationDateIsTheCertificatesDate) {
    Fixture f;
    // identity.date 2026-12-13 is handed to cairo as 2026-12-13T00:00:00Z, which it writes in
    // the PDF date form YYYYMMDDHHmmSS and the zone (PDF 1.7, 7.9.4): 20261213000000Z.
    EXPECT_EQ(creation_date(make(f.in).certificate_pdf), "20261213000000Z");
    f.in.identity.date = "2027-01-02";
    EXPECT_EQ(creation_date(make(f.in).certificate_pdf), "20270102000000Z");
}

TEST(SessionOutputs, RawCsvHasACommentTheHeaderAndEveryReadingInOrder) {
    Fixture f;
    const Outputs out = make(f.in);
    const auto lines = lines_of(out.raw_csv);
    // 251 lines in the example file: its comment, the header and 249 readings.
    ASSERT_EQ(lines.size(), 2U + 249U);
    EXPECT_EQ(lines[0], "# gyrocal raw readings: session S-0001, procedure p");
    EXPECT_EQ(lines[1],
              "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,"
              "gyro_deg");
    // The example's first and last rows, numbers in shortest form ("5.000" is written "5").
    EXPECT_EQ(lines[2], "K,1,60,up,60,5,60,166125,");
    EXPECT_EQ(lines.back(), "E,1,60,east,360,10,360.00001173,,360.000198347");
    const auto counted = [&](const std::string& prefix) {
        return std::count_if(lines.begin() + 2, lines.end(),
                             [&](const std::string& l) { return l.rfind(prefix, 0) == 0; });
    };
    EXPECT_EQ(counted("K,"), 6);
    EXPECT_EQ(counted("Bs,"), 15);
    EXPECT_EQ(counted("E,"), 228);

    // Read back, every value is the input's.
    const auto back = analysis::parse_raw_csv(out.raw_csv, "raw.csv").readings;
    ASSERT_EQ(back.size(), f.in.readings.size());
    for (std::size_t i = 0; i < back.size(); ++i) {
        const auto& x = back[i];
        const auto& y = f.in.readings[i];
        EXPECT_EQ(x.item, y.item) << i;
        EXPECT_EQ(x.repeat, y.repeat) << i;
        EXPECT_EQ(x.rate_deg_s, y.rate_deg_s) << i;
        EXPECT_EQ(x.pointing, y.pointing) << i;
        EXPECT_EQ(x.point_deg, y.point_deg) << i;
        EXPECT_EQ(x.t_s, y.t_s) << i;
        EXPECT_EQ(x.table_deg, y.table_deg) << i;
        EXPECT_EQ(x.gyro_counts, y.gyro_counts) << i;
        EXPECT_EQ(x.gyro_deg, y.gyro_deg) << i;
    }
}

TEST(SessionOutputs, ResultsJsonCarriesTheSessionsIdentity) {
    Fixture f;
    const Outputs out = make(f.in);
    EXPECT_EQ(out.results_json.back(), '\n');
    EXPECT_THAT(out.results_json, HasSubstr(R"("id": "S-0001")"));
    EXPECT_THAT(out.results_json, HasSubstr(R"("date": "2026-12-13")"));
    EXPECT_THAT(out.results_json, HasSubstr(R"("clock": "virtual")"));
    EXPECT_THAT(out.results_json, HasSubstr(R"("readings": 249)"));
    EXPECT_THAT(out.results_json, HasSubstr(R"("temperature_min_c": 20.1)"));
    EXPECT_THAT(out.results_json, HasSubstr(R"("humidity_max_pct": 45.0)"));
    // SHA-256 of the empty procedure text (no files), the standard's test vector.
    EXPECT_THAT(out.results_json,
                HasSubstr("e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"));
}

TEST(SessionOutputs, TheStationAndProcedureAreTheValuesHandedInNotTheFiles) {
    // No file has this name: the outputs take everything from the value (the daemon's is
    // parsed from the journal's snapshot), read nothing from disk.
    const std::string text =
        "station: { name: bay 9 }\n"
        "turntable: { mpe_arcsec: 0.25, model: T-9, serial: S-9 }\n"
        "gyro: { tilt_deg: 0.3 }\n";
    const station::Station bay9 = station::parse_station(text, "/nonexistent/bay9.yaml");
    Fixture f;
    f.in.station = &bay9;
    f.in.procedure_text = "steps: []\n";
    const Outputs out = make(f.in);
    const Json j = Json::parse(out.results_json);
    EXPECT_EQ(j["session"]["station"]["file"], "/nonexistent/bay9.yaml");
    // The hashes of the texts handed in (sha256_hex is checked on FIPS 180-4's vectors).
    EXPECT_EQ(j["session"]["station"]["sha256"], sha256_hex(text));
    EXPECT_EQ(j["session"]["procedure"]["sha256"], sha256_hex("steps: []\n"));
    const Json& type_b = j["inputs"]["type_b"];
    EXPECT_EQ(type_b["turntable.mpe_arcsec"]["value"], 0.25);
    EXPECT_EQ(type_b["turntable.mpe_arcsec"]["from"], "station");
    EXPECT_EQ(type_b["gyro.tilt_deg"]["value"], 0.3);
    // Not stated: Appendix A's 0.005 °/h.
    EXPECT_EQ(type_b["gyro.drift_deg_h"]["value"], 0.005);
    EXPECT_EQ(type_b["gyro.drift_deg_h"]["from"], "Appendix A");
}

TEST(SessionOutputs, TheRunnersReadDelayFlagsComeFromTheAnalysisOnce) {
    // Issue 11.4: the analysis raises each late reading from raw.csv's t_s, on the runner's
    // convention; the runner's own read_delay flags are not added a second time.
    Fixture f;
    const Outputs plain = make(f.in);
    f.in.flags = {{"read_delay", "reading 1 came 31 s after its run's zero"}};
    const Outputs out = make(f.in);
    EXPECT_EQ(out.analysed.flags.size(), plain.analysed.flags.size());
}

TEST(SessionOutputs, DuplicateFlagsCountOnce) {
    Fixture f;
    const Outputs plain = make(f.in);
    // A resumed session replays its checks: the same finding arrives twice (and a third time
    // after another flag). Same code, other message: a different finding, kept.
    f.in.flags = {{"rotation_time", "run 3 read 31 s after its start"},
                  {"rotation_time", "run 3 read 31 s after its start"},
                  {"suspended", "temperature out of band"},
                  {"rotation_time", "run 3 read 31 s after its start"},
                  {"rotation_time", "run 4 read 32 s after its start"}};
    const Outputs out = make(f.in);
    ASSERT_EQ(out.analysed.flags.size(), plain.analysed.flags.size() + 3U);
    const auto count = [&](const std::string& message) {
        return std::count_if(out.analysed.flags.begin(), out.analysed.flags.end(),
                             [&](const analysis::Flag& g) { return g.message == message; });
    };
    EXPECT_EQ(count("run 3 read 31 s after its start"), 1);
    EXPECT_EQ(count("run 4 read 32 s after its start"), 1);
    EXPECT_EQ(count("temperature out of band"), 1);
    // The session's flags follow the analysis's own, in the order first raised.
    const auto& tail = out.analysed.flags;
    const std::size_t n = tail.size();
    EXPECT_EQ(tail[n - 3].message, "run 3 read 31 s after its start");
    EXPECT_EQ(tail[n - 2].message, "temperature out of band");
    EXPECT_EQ(tail[n - 1].message, "run 4 read 32 s after its start");
    // results.json lists it once too.
    std::size_t hits = 0;
    for (std::size_t p = 0; (p = out.results_json.find("run 3 read 31 s", p)) != std::string::npos;
         ++p) {
        ++hits;
    }
    EXPECT_EQ(hits, 1U);
}

// The record of the readings a procedure's items leave out, or "" when there is none.
std::string not_analysed(const Outputs& out) {
    for (const auto& r : out.analysed.records) {
        if (r.code == "readings_not_analysed") {
            return r.message;
        }
    }
    return "";
}

TEST(SessionOutputs, OnlyTheItemsTheProcedureListsAreAnalysed) {
    // Issue 10.3. The example's 249 readings: 6 K, 15 Bs and 228 E: 10 repeats of the 12 points
    // at 60 °/s pointing up, 12 at each of seven more rates and at two more pointings. E alone
    // is formed from the first repeat's 12, so 249 − 12 = 237 are left out.
    Fixture f;
    f.plan.analysis = {engine::AnalysisItem::E};
    const Outputs e = make(f.in);
    EXPECT_TRUE(e.analysed.e.has_value());
    EXPECT_FALSE(e.analysed.k || e.analysed.bs || e.analysed.r || e.analysed.cv || e.analysed.cg);
    EXPECT_THAT(not_analysed(e), StartsWith("237 of the 249 readings feed no item the "
                                            "procedure analyses (E)"));
    // raw.csv and the session's count keep every reading, left out or not.
    EXPECT_EQ(lines_of(e.raw_csv).size(), 2U + 249U);
    const Json j = Json::parse(e.results_json);
    EXPECT_EQ(j["session"]["readings"], 249);
    EXPECT_EQ(j["inputs"]["rows"], 249);

    // R takes every repeat there, 120 readings: 249 − 120 = 129 left out; E comes with it.
    f.plan.analysis = {engine::AnalysisItem::R};
    const Outputs r = make(f.in);
    EXPECT_TRUE(r.analysed.e && r.analysed.r);
    EXPECT_FALSE(r.analysed.cv || r.analysed.cg);
    EXPECT_THAT(not_analysed(r), StartsWith("129 of the 249 readings"));

    // Every item listed: nothing is left out, and nothing is recorded.
    f.plan.analysis = {engine::AnalysisItem::K, engine::AnalysisItem::Kl, engine::AnalysisItem::Bs,
                       engine::AnalysisItem::E, engine::AnalysisItem::R,  engine::AnalysisItem::Cv,
                       engine::AnalysisItem::Cg};
    const Outputs all = make(f.in);
    EXPECT_TRUE(all.analysed.k && all.analysed.bs && all.analysed.cv && all.analysed.cg);
    EXPECT_EQ(not_analysed(all), "");
}

TEST(SessionOutputs, AnItemTheProcedureDoesNotListCannotFailTheAnalysis) {
    // The example's last reading, line 251 of raw.csv (the comment, the header, then reading
    // 249), is the east sequence's 360°. Moved to 45°, where the up reference has no reading
    // (its points are 30°, 60°, …, 360°), it makes Cg impossible.
    Fixture f;
    ASSERT_EQ(f.in.readings.back().pointing, metrology::Pointing::east);
    f.in.readings.back().point_deg = 45.0;
    try {
        (void)make_outputs(f.in);  // no items listed: every one is analysed
        ADD_FAILURE() << "Cg was formed without a reference at 45°";
    } catch (const InputError& e) {
        EXPECT_THAT(e.summary(), HasSubstr("raw.csv:251:"));
        EXPECT_THAT(e.summary(), HasSubstr("Cg (7.7): no reference reading (up) at point 45°"));
    }
    // A procedure that lists E and Cv does not form Cg: its readings are left out (the 24 at
    // north and east, 9 repeats of 12 up, 6 K and 15 Bs: 24 + 108 + 21 = 153).
    f.plan.analysis = {engine::AnalysisItem::E, engine::AnalysisItem::Cv};
    const Outputs out = make(f.in);
    EXPECT_TRUE(out.analysed.e && out.analysed.cv);
    EXPECT_FALSE(out.analysed.cg);
    EXPECT_THAT(not_analysed(out), StartsWith("153 of the 249 readings"));
}

}  // namespace
}  // namespace gyrocal::outputs
