// `gyrocal run` and the certificate's records (issue 12): a standard past its due date stops
// the calibration before anything moves unless overridden, and the override is on the
// certificate (PDF page 1, results.json, the DCC); the DCC validates against the PTB schema,
// offline, with xmllint (libxml2-utils), not with our own reading of it.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gyrocal/cli/cli.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kSource = GYROCAL_SOURCE_DIR;

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// config/sim.yaml with the turntable's due date replaced.
// With `faults` at the top of its sim: section (the last section).
fs::path station_due(const fs::path& dir, const std::string& due, const std::string& faults = "") {
    std::string text = slurp(kSource + "/config/sim.yaml");
    const std::string key = "  due: 2030-06-30\n  driver: { type: sim-turntable }";
    const auto at = text.find(key);
    EXPECT_NE(at, std::string::npos) << "config/sim.yaml's turntable due: line moved";
    text.replace(at, key.size(), "  due: " + due + "\n  driver: { type: sim-turntable }");
    const auto sim = text.find("\nsim:\n");
    EXPECT_NE(sim, std::string::npos);
    text.insert(sim + 6, faults);
    const fs::path p = dir / "station.yaml";
    std::ofstream(p) << text;
    return p;
}

struct Outcome {
    int code;
    std::string out;
    std::string err;
};

Outcome run_on(const fs::path& station, const fs::path& out, std::vector<std::string> more) {
    std::vector<std::string> args{"run",
                                  "--station",
                                  station.string(),
                                  "--procedure",
                                  kSource + "/procedures/clause7/k-scale-factor.yaml",
                                  "--out",
                                  out.string(),
                                  "--plugins",
                                  GYROCAL_PLUGIN_BUILD_DIR,
                                  "--yes",
                                  "--session-id",
                                  "due-test",
                                  "--date",
                                  "2026-12-21",
                                  "--operator",
                                  "A. Operator",
                                  "--laboratory",
                                  kSource + "/config/laboratory.yaml",
                                  "--customer",
                                  "ACME <Gyro> & Co"};
    args.insert(args.end(), more.begin(), more.end());
    std::ostringstream o;
    std::ostringstream e;
    const int code = run(args, o, e);
    return {code, o.str(), e.str()};
}

test::ToolRun validate_dcc(const fs::path& xml) {
    return test::run_tool("XML_CATALOG_FILES=" + test::quoted(kSource + "/data/dcc/catalog.xml") +
                          " xmllint --nonet --noout --schema " +
                          test::quoted(kSource + "/data/dcc/dcc.xsd") + " " + test::quoted(xml));
}

TEST(CertificateRun, AStandardPastItsDueDateIsRefusedNamingItAndTheDate) {
    const test::TempDir dir;
    const auto out = dir.path() / "out";
    const Outcome o = run_on(station_due(dir.path(), "2026-01-31"), out, {});
    EXPECT_EQ(o.code, 2) << o.err;
    EXPECT_THAT(o.err, HasSubstr("turntable"));
    EXPECT_THAT(o.err, HasSubstr("serial SIM-T-0001"));
    EXPECT_THAT(o.err, HasSubstr("was due 2026-01-31"));
    EXPECT_THAT(o.err, HasSubstr("--override REASON"));
    EXPECT_FALSE(fs::exists(out / "raw.csv"));  // nothing moved, nothing written
}

TEST(CertificateRun, AStandardDueTodayIsStillInDate) {
    const test::TempDir dir;
    const Outcome o = run_on(station_due(dir.path(), "2026-12-21"), dir.path() / "out", {});
    EXPECT_EQ(o.code, 0) << o.err;
}

TEST(CertificateRun, AnOverrideRunsAndTheCertificateSaysSo) {
    const test::TempDir dir;
    const auto out = dir.path() / "out";
    const std::string reason = "recalibration booked for 2027-01-05; MPE checked on 2026-12-01";
    // With flags too: the instrument in warm-up for its first 30 s (a K run's reading, each
    // flagged gyro_warmup), so the DCC validated below carries an override and flags.
    const Outcome o =
        run_on(station_due(dir.path(), "2026-01-31",
                           "  faults:\n    gyro_status:\n      - { status: warmup, start_s: 0, "
                           "duration_s: 30 }\n"),
               out, {"--override", reason});
    ASSERT_EQ(o.code, 0) << o.err;
    EXPECT_THAT(o.err, HasSubstr("overridden"));

    // Page 1 of the PDF: the deviation, with its reason and who gave it.
    const std::string page1 = test::pdf_text(out / "certificate.pdf", 1, 1);
    EXPECT_THAT(page1, HasSubstr("Override: turntable gyrocal project gyrocal-sim turntable "
                                 "serial SIM-T-0001 (certificate SIM-CAL-T-2026-001) was due "
                                 "2026-01-31"));
    EXPECT_THAT(page1, HasSubstr(reason));
    EXPECT_THAT(page1, HasSubstr("(A. Operator)"));
    EXPECT_THAT(page1, HasSubstr("gyrocal demonstration laboratory"));
    EXPECT_THAT(page1, HasSubstr("ACME <Gyro> & Co"));

    const auto results = nlohmann::json::parse(slurp(out / "results.json"));
    ASSERT_EQ(results["session"]["overrides"].size(), 1u);
    EXPECT_EQ(results["session"]["overrides"][0]["reason"], reason);
    EXPECT_EQ(results["session"]["standards"][0]["due"], "2026-01-31");
    EXPECT_EQ(results["certificate"]["issued"], false);
    ASSERT_FALSE(results["flags"].empty());
    EXPECT_THAT(page1, HasSubstr("instrument still warming up"));

    // The DCC: valid against DCC 3.2.1 offline, and it carries the override and the customer
    // escaped.
    const auto valid = validate_dcc(out / "certificate.xml");
    EXPECT_EQ(valid.status, 0) << valid.output;
    const std::string xml = slurp(out / "certificate.xml");
    EXPECT_THAT(xml, HasSubstr(reason));
    EXPECT_THAT(xml, HasSubstr("gyro_warmup"));
    EXPECT_THAT(xml, HasSubstr("ACME &lt;Gyro&gt; &amp; Co"));
    EXPECT_THAT(xml, Not(HasSubstr("ACME <Gyro>")));
}

TEST(CertificateRun, ALaboratoryFileWithAnUnknownKeyIsBadInputAtItsLine) {
    const test::TempDir dir;
    const fs::path lab = dir.path() / "lab.yaml";
    std::ofstream(lab) << "laboratory:\n  name: L\n  adress: typo\n";
    const Outcome o =
        run_on(kSource + "/config/sim.yaml", dir.path() / "out", {"--laboratory", lab.string()});
    EXPECT_EQ(o.code, 2);
    EXPECT_THAT(o.err, HasSubstr(lab.string() + ":3:3: laboratory.adress: unknown key"));
}

TEST(CertificateRun, AControlCharacterInTheCustomerIsBadInputBeforeAnythingMoves) {
    const test::TempDir dir;
    const Outcome o =
        run_on(kSource + "/config/sim.yaml", dir.path() / "out", {"--customer", "a\x1b[2Jb"});
    EXPECT_EQ(o.code, 2);
    EXPECT_THAT(o.err, HasSubstr("--customer"));
    EXPECT_FALSE(fs::exists(dir.path() / "out" / "raw.csv"));
}

}  // namespace
}  // namespace gyrocal::cli
