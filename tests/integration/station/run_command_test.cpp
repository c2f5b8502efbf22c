// `gyrocal run` on the embedded simulated station, in virtual time, end to end.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gyrocal/cli/cli.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;

const std::string kSource = GYROCAL_SOURCE_DIR;

struct Outcome {
    int code;
    std::string out;
    std::string err;
};

Outcome gyrocal(std::vector<std::string> args) {
    std::ostringstream out;
    std::ostringstream err;
    const int code = run(args, out, err);
    return {code, out.str(), err.str()};
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(RunCommand, Clause74OnTheSimulatedStation) {
    test::TempDir dir;
    const auto out = dir.path() / "session";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               kSource + "/procedures/clause7/position-deviation.yaml", "--out",
                               out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes",
                               "--instrument-serial", "SN-7", "--session-id", "t74"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    // 7.4: twelve runs of 0→30°…360°, one E reading each, plus the header and a comment line.
    const std::string csv = slurp(out / "raw.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 12 + 2);
    const json r = json::parse(slurp(out / "results.json"));
    ASSERT_TRUE(r["E"].is_object());
    EXPECT_EQ(r["E"]["points"].size(), 12U);
    // The injected errors at these points stay under 1.5″ (scale 0.4 ppm·360° = 0.52″,
    // rate error 0.23″ at 60 °/s over 360°, non-linearity ≤ 0.5″, positioning ≤ 0.08″, the
    // tilt-coupled Earth rate and noise ≈ 0.1″).
    EXPECT_LT(r["E"]["value"].get<double>(), 1.5);
    EXPECT_TRUE(r["R"].is_null());  // one repeat
    EXPECT_EQ(r["session"]["id"], "t74");
    EXPECT_EQ(r["session"]["instrument"]["serial"], "SN-7");
    EXPECT_EQ(r["session"]["clock"], "virtual");
    EXPECT_EQ(r["session"]["procedure"]["sha256"].get<std::string>().size(), 64U);
    EXPECT_TRUE(std::filesystem::exists(out / "certificate.pdf"));
}

// `gyrocal run` of a shipped procedure on the simulated station, then `gyrocal analyze` of its
// raw.csv: the results.json of each.
struct RunAndAnalyze {
    json from_run;
    json from_analyze;
};
RunAndAnalyze run_and_analyze(const std::string& procedure) {
    test::TempDir dir;
    const auto out = dir.path() / "s";
    RunAndAnalyze r;
    const Outcome run = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                                 kSource + "/procedures/clause7/" + procedure, "--out",
                                 out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
    EXPECT_EQ(run.code, kExitOk) << run.err;
    const Outcome a = gyrocal({"analyze", (out / "raw.csv").string(), "--station",
                               kSource + "/config/sim.yaml", "--json"});
    EXPECT_EQ(a.code, kExitOk) << a.err;
    if (run.code == kExitOk && a.code == kExitOk) {
        r.from_run = json::parse(slurp(out / "results.json"));
        r.from_analyze = json::parse(a.out);
    }
    return r;
}

TEST(RunCommand, AnalyzeOfTheRawDataReproducesTheResults) {
    const auto [from_run, from_analyze] = run_and_analyze("k-scale-factor.yaml");
    ASSERT_FALSE(from_run.is_null());
    EXPECT_EQ(from_run["K"]["value"], from_analyze["K"]["value"]);
    EXPECT_EQ(from_run["K"]["Ki"], from_analyze["K"]["Ki"]);
    EXPECT_EQ(from_run["Kl"], from_analyze["Kl"]);
    // 7.1 on the sim: K_true = 2768·(1 + 0.4e-6) = 2768.0011 counts/°; the periodic
    // non-linearity (0.5″) adds at most 0.5/3600/60 = 2.3e-6 relative (0.0064 counts/°) at 60°.
    EXPECT_NEAR(from_run["K"]["value"].get<double>(), 2768.0011, 0.01);
    EXPECT_TRUE(from_run["K"]["earth_rate_corrected"].get<bool>());
}

TEST(RunCommand, AnalyzeOfTheFullCampaignsRawDataRaisesTheSameFlags) {
    // Issue 11.4: the runner times a reading at the mean of its latch times and flags it past
    // Appendix A's 0.5 min; `gyrocal analyze` must raise exactly those flags from raw.csv's
    // t_s, on every sequence (the 1 and 10 °/s ones are the late ones), not only on 7.4's.
    const auto [from_run, from_analyze] = run_and_analyze("full.yaml");
    ASSERT_FALSE(from_run.is_null());
    std::size_t late = 0;
    for (const auto& f : from_run["flags"]) {
        late += f["code"] == "read_delay" ? 1U : 0U;
    }
    // 0→360° at 1 °/s alone takes 6 min: the twelve 1 °/s stops are all late, and at 10 °/s
    // 300°, 330° and 360° (30 s, 33 s, 36 s of turning, plus the settle) are.
    EXPECT_EQ(late, 15U);
    EXPECT_EQ(from_run["flags"], from_analyze["flags"]);
    // Issue 11.5: the Earth-rate compensation is recorded before 7.3 (up) and after each
    // re-pointing (north, east), apart from the flags; sim.yaml's instrument tracks it itself.
    std::vector<std::string> compensated;
    std::string bounds;
    for (const auto& r : from_run["records"]) {
        if (r["code"] == "earth_rate_compensation") {
            compensated.push_back(r["message"]);
        } else if (r["code"] == "rotation_time_bound") {
            bounds = r["message"];
        }
    }
    ASSERT_EQ(compensated.size(), 3U);
    EXPECT_NE(compensated[0].find("axis up"), std::string::npos);
    EXPECT_NE(compensated[2].find("axis east"), std::string::npos);
    // Issue 11.3, the bounds on the record: 7.4's 2 s at 60 °/s; 2 s + v/(60 °/s²) elsewhere,
    // 300 °/s: 2 + 5 = 7 s.
    EXPECT_NE(bounds.find(" 60 °/s 2 s;"), std::string::npos) << bounds;
    EXPECT_NE(bounds.find(" 300 °/s 7 s"), std::string::npos) << bounds;
    EXPECT_TRUE(from_analyze["records"].empty());
}

TEST(RunCommand, AnInvalidProcedureMovesNothingAndWritesNothing) {
    test::TempDir dir;
    const auto bad = dir.write("bad.yaml", "procedure: x\nsteps:\n  - fly: 3\n");
    const auto out = dir.path() / "never";
    const Outcome o =
        gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure", bad.string(),
                 "--out", out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("bad.yaml:3:"));
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RunCommand, APromptWithoutAnOperatorStopsTheSession) {
    // full.yaml asks the operator to mount the instrument; without --yes and no terminal the
    // session stops at once, having taken no reading.
    test::TempDir dir;
    const auto out = dir.path() / "s";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               kSource + "/procedures/clause7/full.yaml", "--out", out.string(),
                               "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("the operator did not confirm"));
    EXPECT_THAT(o.err, HasSubstr("the 0 readings taken are in"));
}

TEST(RunCommand, TheDevicesLogToStderrUnderTheirRoles) {
    // A station whose turntable controller is not there: the run stops at the connect, and
    // the driver's own line reaches stderr named after its role.
    test::TempDir dir;
    const auto station = dir.path() / "bay-2.yaml";
    std::filesystem::copy(GYROCAL_TEST_DATA_DIR "/unplugged-station.yaml", station);
    std::filesystem::copy(kSource + "/config/protocols", dir.path() / "protocols",
                          std::filesystem::copy_options::recursive);
    const Outcome o = gyrocal({"run", "--station", station.string(), "--procedure",
                               kSource + "/procedures/clause7/position-deviation.yaml", "--out",
                               (dir.path() / "s").string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitFailure) << o.err;
    EXPECT_THAT(o.err, HasSubstr("warning: turntable: cannot open rtu /nonexistent/ttyUSB9 "))
        << o.err;
}

}  // namespace
}  // namespace gyrocal::cli
