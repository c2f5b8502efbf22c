// `gyrocal analyze` end to end, in-process: arguments in, exit code and output out.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_outcome.hpp"
#include "gyrocal/cli/cli.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

using test::gyrocal;
using test::Outcome;

json analyze_json(std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"analyze", kData, "--station", kStation, "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const Outcome o = gyrocal(args);
    EXPECT_EQ(o.code, kExitOk) << o.err;
    return json::parse(o.out);
}

TEST(AnalyzeCommand, JsonHasEveryItemWithItsUnit) {
    const json j = analyze_json();
    EXPECT_EQ(j["K"]["unit"], "counts/deg");
    EXPECT_EQ(j["K"]["Ki"].size(), 6U);
    EXPECT_TRUE(j["K"]["lsq"].is_number());
    EXPECT_EQ(j["Kl"]["unit"], "%");
    EXPECT_EQ(j["Bs"]["unit"], "deg/h");
    EXPECT_TRUE(j["Bs"]["range_based"].is_number());
    EXPECT_EQ(j["E"]["unit"], "arcsec");
    EXPECT_EQ(j["E"]["points"].size(), 12U);
    EXPECT_EQ(j["R"]["points"].size(), 12U);
    EXPECT_EQ(j["Cv"]["unit"], "%");
    EXPECT_EQ(j["Cv"]["conditions"].size(), 7U);  // 1, 10, 100, 150, 200, 250, 300 °/s
    EXPECT_EQ(j["Cg"]["conditions"], json({"north", "east"}));
    const json& u = j["uncertainty"];
    // The station gives a latitude: Appendix A's four and the tilt-coupled Earth rate u(θE).
    ASSERT_EQ(u["components"].size(), 5U);
    EXPECT_EQ(u["components"][0]["name"], "u(p)");
    EXPECT_EQ(u["components"][0]["type"], "B");
    EXPECT_EQ(u["components"][3]["name"], "u(θE)");
    EXPECT_EQ(u["components"][4]["type"], "A");
    // The Monte Carlo beside the budget, with its seed and trials.
    EXPECT_EQ(u["monte_carlo"]["run"], true);
    EXPECT_GE(u["monte_carlo"]["trials"].get<std::size_t>(), 20000U);
    EXPECT_TRUE(u["monte_carlo"]["validation"]["validated"].is_boolean());
    EXPECT_EQ(u["k"], 2.0);
    // U = k·u_c exactly, unrounded.
    EXPECT_DOUBLE_EQ(u["U_arcsec"].get<double>(), 2.0 * u["uc_arcsec"].get<double>());
}

TEST(AnalyzeCommand, ExampleDataRecoversTheTruthItWasMadeFrom) {
    // tests/data/make_example.py: K_true = 2768.1234 counts/° with a +3 ppm bow
    // sin(πθ/360); over θ = 60…360 the bow's mean is (0.5 + 0.866 + 1 + 0.866 + 0.5 + 0)/6
    // = 0.622, so mean Kᵢ = 2768.1234·(1 + 1.866e-6) = 2768.1286, give or take half a count
    // over 60° (0.008 counts/°) of quantisation.
    const json j = analyze_json();
    EXPECT_NEAR(j["K"]["value"].get<double>(), 2768.1286, 0.01);
    EXPECT_TRUE(j["K"]["earth_rate_corrected"].get<bool>());
    // 40° N: 15.04107·sin 40° = 9.6683 °/h.
    EXPECT_NEAR(j["K"]["earth_rate_deg_h"].get<double>(), 9.6683, 1e-3);
    // The tilt term alone is ±0.0785″ and the scale error 0.4 ppm·360° = 0.52″ at 360°: E is
    // dominated by the latter, with 0.06″ noise and 0.08″ of table error about it.
    EXPECT_NEAR(j["E"]["value"].get<double>(), 0.52, 0.25);
    // R: noise 0.06″ and table error uniform ±0.08″ (σ 0.046″) → σ(E) ≈ 0.076″ per point;
    // the largest of twelve Bessel estimates on ten repeats lands near 0.1″.
    EXPECT_GT(j["R"]["value"].get<double>(), 0.05);
    EXPECT_LT(j["R"]["value"].get<double>(), 0.15);
}

TEST(AnalyzeCommand, WithoutLatitudeKIsOffByTheEarthRate) {
    // No station: 9.668 °/h · 5 s = 0.01343° over the 60° run is 224 ppm; averaged over the six
    // runs (t/θ from 5/60 to 10/360) K comes out ≥ 50 ppm high (0.14 counts/°).
    const Outcome o = gyrocal({"analyze", kData, "--json"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const json j = json::parse(o.out);
    EXPECT_FALSE(j["K"]["earth_rate_corrected"].get<bool>());
    EXPECT_GT(j["K"]["value"].get<double>() - 2768.1286, 0.14);
    EXPECT_TRUE(j["inputs"]["station"].is_null());
    EXPECT_EQ(j["inputs"]["type_b"]["turntable.mpe_arcsec"]["from"], "Appendix A");
}

TEST(AnalyzeCommand, McSeedIsRecordedAndChangesNoReportedFigure) {
    // Issue 23.3: --mc-seed N seeds the Monte Carlo and results.json records it; the run
    // converges at δ/5 (tolerance_scale 0.2, JCGM 101 8.2), so the reported U and the GUM's
    // verdict are those of any other seed.
    const json a = analyze_json({"--mc-seed", "1"});
    const json b = analyze_json({"--mc-seed", "2"});
    const json& ma = a["uncertainty"]["monte_carlo"];
    const json& mb = b["uncertainty"]["monte_carlo"];
    EXPECT_EQ(ma["seed"], 1);
    EXPECT_EQ(mb["seed"], 2);
    EXPECT_EQ(ma["tolerance_scale"], 0.2);
    EXPECT_TRUE(ma["converged"].get<bool>());
    EXPECT_NE(ma["u_arcsec"], mb["u_arcsec"]);  // other trials
    EXPECT_EQ(a["uncertainty"]["reported"]["U_arcsec"], b["uncertainty"]["reported"]["U_arcsec"]);
    EXPECT_EQ(ma["validation"]["validated"], mb["validation"]["validated"]);
    // A shortest interval that did not meet the stopping rule is not stated.
    EXPECT_TRUE(ma["shortest"].is_null() || ma["shortest"].is_object());
    EXPECT_EQ(gyrocal({"analyze", kData, "--mc-seed", "x"}).code, kExitBadInput);
}

TEST(AnalyzeCommand, KlBsAndRCarryAnUncertaintyWithItsModel) {
    // Issue 23.4: each with u, k, U = k·u and the model's sentence.
    const json j = analyze_json();
    for (const char* item : {"Kl", "Bs", "R"}) {
        SCOPED_TRACE(item);
        const json& u = j[item]["uncertainty"];
        ASSERT_TRUE(u.is_object());
        EXPECT_GT(u["u"].get<double>(), 0.0);
        EXPECT_EQ(u["k"], 2.0);
        EXPECT_DOUBLE_EQ(u["U"].get<double>(), 2.0 * u["u"].get<double>());
        EXPECT_FALSE(u["model"].get<std::string>().empty());
    }
    // R from ten repeats: u(R) = R/√18 (GUM E.4.3), ν = 9.
    EXPECT_NEAR(j["R"]["uncertainty"]["u"].get<double>(),
                j["R"]["value"].get<double>() / std::sqrt(18.0), 1e-12);
    EXPECT_EQ(j["R"]["uncertainty"]["nu_eff"], 9.0);
    // --welch: k = t95(9) = 2.262157 for R, t95(∞) = 1.959964 for the Type B Kl.
    const json w = analyze_json({"--welch"});
    EXPECT_NEAR(w["R"]["uncertainty"]["k"].get<double>(), 2.262157, 1e-5);
    EXPECT_NEAR(w["Kl"]["uncertainty"]["k"].get<double>(), 1.959964, 1e-5);
    EXPECT_GT(w["Cv"]["k"].get<double>(), 1.959964);
}

TEST(AnalyzeCommand, CoverageOptions) {
    const json fixed3 = analyze_json({"--k", "3"});
    EXPECT_EQ(fixed3["uncertainty"]["k"], 3.0);
    EXPECT_DOUBLE_EQ(fixed3["uncertainty"]["U_arcsec"].get<double>(),
                     3.0 * fixed3["uncertainty"]["uc_arcsec"].get<double>());
    const json welch = analyze_json({"--welch"});
    EXPECT_EQ(welch["uncertainty"]["coverage"], "welch_satterthwaite");
    // ν_eff is tens of degrees of freedom here (u(r) with ν = 9 is about half the variance),
    // so t₉₅ lies between t₉₅(∞) = 1.960 and t₉₅(9) = 2.262.
    EXPECT_GT(welch["uncertainty"]["k"].get<double>(), 1.96);
    EXPECT_LT(welch["uncertainty"]["k"].get<double>(), 2.262);
}

TEST(AnalyzeCommand, ConsistencyVariantOption) {
    const json range = analyze_json({"--consistency", "range"});
    EXPECT_EQ(range["Cv"]["variant"], "range");
    EXPECT_EQ(range["Cv"]["value"], range["Cv"]["range"]);
    EXPECT_EQ(range["Cg"]["value"], range["Cg"]["range"]);
}

TEST(AnalyzeCommand, AbsentItemsAreNullNotZero) {
    test::TempDir dir;
    const auto csv = dir.write("k.csv",
                               "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,"
                               "gyro_counts,gyro_deg\nK,1,60,up,60,3,60,166200,\n");
    const Outcome o = gyrocal({"analyze", csv.string(), "--json"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const json j = json::parse(o.out);
    EXPECT_TRUE(j["K"].is_object());
    for (const char* item : {"Kl", "Bs", "E", "R", "Cv", "Cg", "uncertainty"}) {
        EXPECT_TRUE(j[item].is_null()) << item;
    }
}

TEST(AnalyzeCommand, TableShowsTheSevenItemsAndTheUncertainty) {
    const Outcome o = gyrocal({"analyze", kData, "--station", kStation});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    for (const char* item : {"scale factor K", "scale-factor linearity Kl", "zero drift Bs",
                             "angular position deviation E", "angular position repeatability R",
                             "rate consistency Cv", "pointing consistency Cg"}) {
        EXPECT_THAT(o.out, HasSubstr(item));
    }
    EXPECT_THAT(o.out,
                HasSubstr("Measurement uncertainty of the angular position deviation: U = "));
    EXPECT_THAT(o.out, HasSubstr("k = 2"));
}

TEST(AnalyzeCommand, BadCsvFailsWithItsPlaceAndWritesNothing) {
    test::TempDir dir;
    const auto csv = dir.write("bad.csv",
                               "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,"
                               "gyro_counts,gyro_deg\nE,1,60,up,30,4,30,,30.0001\n"
                               "E,1,60,up,60,5,60,,sixty\n");
    const Outcome o = gyrocal({"analyze", csv.string(), "--json"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_TRUE(o.out.empty());
    // Line 3, "E,1,60,up,60,5,60,," is 19 characters: gyro_deg at column 20.
    EXPECT_THAT(o.err, HasSubstr(csv.string() + ":3:20: gyro_deg: expected a number"));
}

TEST(AnalyzeCommand, AnalysisErrorFailsAndWritesNothing) {
    test::TempDir dir;
    const auto csv = dir.write("nocv.csv",
                               "item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,"
                               "gyro_counts,gyro_deg\nE,1,10,up,30,7,30,,30.0001\n");
    const Outcome o = gyrocal({"analyze", csv.string()});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_TRUE(o.out.empty());
    EXPECT_THAT(o.err, HasSubstr("Cv (7.6) needs the reference sequence at 60 deg/s"));
}

TEST(AnalyzeCommand, BadStationFileFails) {
    test::TempDir dir;
    const auto station = dir.write("station.yaml", "gyro:\n  drift_deg_h: fast\n");
    const Outcome o = gyrocal({"analyze", kData, "--station", station.string()});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_TRUE(o.out.empty());
    EXPECT_THAT(o.err, HasSubstr(station.string() + ":2:16: gyro.drift_deg_h: expected a number"));
    const Outcome missing = gyrocal({"analyze", kData, "--station", "/nonexistent.yaml"});
    EXPECT_EQ(missing.code, kExitBadInput);
    EXPECT_THAT(missing.err, HasSubstr("/nonexistent.yaml: cannot open"));
}

TEST(AnalyzeCommand, UsageErrors) {
    // Each is exit 2 with one line naming the problem and the hint to the command's help.
    const auto usage = [](const std::vector<std::string>& args, const std::string& problem) {
        const Outcome o = gyrocal(args);
        EXPECT_EQ(o.code, kExitBadInput) << problem;
        EXPECT_TRUE(o.out.empty()) << problem;
        EXPECT_THAT(o.err, HasSubstr("gyrocal analyze: " + problem));
        EXPECT_THAT(o.err, HasSubstr("see 'gyrocal analyze --help'"));
    };
    usage({"analyze"}, "FILE is required");
    usage({"analyze", kData, "--frobnicate"},
          "The following argument was not expected: --frobnicate");
    usage({"analyze", kData, kData}, "The following argument was not expected: " + kData);
    usage({"analyze", kData, "--k", "two"}, "--k: expected");
    usage({"analyze", kData, "--k", "0"}, "--k: expected");
    usage({"analyze", kData, "--k", "2", "--welch"}, "--welch excludes --k");
    usage({"analyze", kData, "--station"}, "--station: 1 required FILE missing");
    usage({"analyze", kData, "--consistency", "median"}, "--consistency: median not in");
    EXPECT_EQ(gyrocal({}).code, kExitBadInput);
    EXPECT_EQ(gyrocal({"bogus"}).code, kExitBadInput);
    EXPECT_THAT(gyrocal({"bogus"}).err, HasSubstr("unknown command 'bogus'"));
    EXPECT_EQ(gyrocal({"--version"}).code, kExitOk);
}

TEST(AnalyzeCommand, CertificateOptionWritesThePdfBesideTheTable) {
    test::TempDir dir;
    const auto pdf = dir.path() / "certificate.pdf";
    const Outcome o = gyrocal({"analyze", kData, "--station", kStation, "--certificate",
                               pdf.string(), "--instrument-model", "RLG-90", "--instrument-serial",
                               "SN-77", "--operator", "A. Operator", "--session-id", "S-1"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("Measurement uncertainty of the angular position deviation"));
    ASSERT_TRUE(std::filesystem::exists(pdf));
    std::ifstream in(pdf, std::ios::binary);
    std::string head(5, '\0');
    in.read(head.data(), 5);
    EXPECT_EQ(head, "%PDF-");
    EXPECT_FALSE(std::filesystem::exists(dir.path() / ".certificate.pdf.tmp"));
}

TEST(AnalyzeCommand, UnwritableCertificateFailsAndPrintsNothing) {
    test::TempDir dir;
    const auto pdf = dir.path() / "missing" / "certificate.pdf";
    const Outcome o =
        gyrocal({"analyze", kData, "--station", kStation, "--certificate", pdf.string()});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("io: cannot write " + pdf.string()));
    EXPECT_TRUE(o.out.empty());
    EXPECT_FALSE(std::filesystem::exists(pdf));
}

TEST(AnalyzeCommand, CertificateOptionsNeedValues) {
    for (const std::string option : {"--certificate", "--operator"}) {
        const Outcome missing = gyrocal({"analyze", kData, option});
        EXPECT_EQ(missing.code, kExitBadInput) << option;
        EXPECT_THAT(missing.err, HasSubstr("gyrocal analyze: " + option + ": 1 required"));
        const Outcome empty = gyrocal({"analyze", kData, option, ""});
        EXPECT_EQ(empty.code, kExitBadInput) << option;
        EXPECT_THAT(empty.err, HasSubstr("gyrocal analyze: " + option + ": needs a value"));
    }
}

TEST(DriversCommand, ListsTheTypesOfThePlugins) {
    const Outcome o = gyrocal({"drivers", "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("sim-turntable  (turntable, plugin sim)"));
    EXPECT_THAT(o.out, HasSubstr("sim-gyro  (gyro, plugin sim)"));
    EXPECT_THAT(o.out, HasSubstr("poll_interval_ms"));
}

TEST(DriversCommand, AMissingDirectoryIsAnError) {
    const Outcome o = gyrocal({"drivers", "--plugins", "/nonexistent/plugins"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("/nonexistent/plugins: no such plugin directory"));
}

}  // namespace
}  // namespace gyrocal::cli
