// What the gyro's DAQ reports reaches the record (issue 10, "Readings carry device status"):
// `gyrocal run` on the embedded simulated station with the instrument in warm-up at the start
// and a frame lost before every sample, then results.json and the certificate's text.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gyrocal/cli/cli.hpp"
#include "pdf_tools.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;
using test::pdf_text;

const std::string kSource = GYROCAL_SOURCE_DIR;

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// config/sim.yaml with `faults` put at the top of its sim: section (the last section).
std::filesystem::path station_with(const std::filesystem::path& dir, const std::string& faults) {
    std::string text = slurp(kSource + "/config/sim.yaml");
    const auto at = text.find("\nsim:\n");
    text.insert(at + 6, faults);
    const auto path = dir / "sim.yaml";
    std::ofstream(path) << text;
    std::filesystem::copy(kSource + "/config/protocols", dir / "protocols");
    return path;
}

// 7.4 on the simulated station: twelve runs, one reading of 1 s (ten triggers) each.
// - warm-up during the first 30 s of station time: only the first run's reading, taken a few
//   seconds in (0° to 30° at 60 °/s, a settle, then the reading), carries the bit;
// - lose_frame throughout: each of a reading's ten latched samples follows a sequence number
//   that never came, so every reading has exactly 10 frames lost before its samples (the
//   zero's baseline sample is read, not pushed, so it skips none).
TEST(DeviceFlags, WarmUpAndLostFramesAreFlaggedInTheResultsAndOnTheCertificate) {
    test::TempDir dir;
    const auto station =
        station_with(dir.path(),
                     "  faults:\n"
                     "    gyro_status:\n"
                     "      - { status: warmup, start_s: 0, duration_s: 30 }\n"
                     "      - { status: lose_frame, start_s: 0, duration_s: 1e8 }\n");
    const auto out = dir.path() / "session";
    std::ostringstream o;
    std::ostringstream e;
    const std::vector<std::string> args{"run",
                                        "--station",
                                        station.string(),
                                        "--procedure",
                                        kSource + "/procedures/clause7/position-deviation.yaml",
                                        "--out",
                                        out.string(),
                                        "--plugins",
                                        GYROCAL_PLUGIN_BUILD_DIR,
                                        "--yes"};
    const int code = run(args, o, e);
    ASSERT_EQ(code, kExitOk) << e.str();

    const json r = json::parse(slurp(out / "results.json"));
    int warmup = 0;
    int lost = 0;
    for (const auto& f : r["flags"]) {
        const std::string c = f["code"];
        const std::string m = f["message"];
        if (c == "gyro_warmup") {
            ++warmup;
            EXPECT_THAT(m, HasSubstr("the instrument reported warm-up"));
        } else if (c == "frames_lost") {
            ++lost;
            EXPECT_THAT(m, HasSubstr(": 10 gyro frame(s) lost"));
        }
    }
    EXPECT_EQ(warmup, 1);
    EXPECT_EQ(lost, 12);

    // raw.csv keeps each reading's flags (docs/metrology.md "Raw data CSV"): the first reading was
    // taken in warm-up and after lost frames, every other one after lost frames only; `gyrocal
    // analyze` of it raises the same flags, one a reading.
    const std::string csv = slurp(out / "raw.csv");
    EXPECT_THAT(csv, HasSubstr(",gyro_deg,flags\n"));
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 12 + 2);
    std::size_t rows_lost = 0;
    for (std::size_t at = csv.find(",frames_lost"); at != std::string::npos;
         at = csv.find(",frames_lost", at + 1)) {
        ++rows_lost;
    }
    EXPECT_EQ(rows_lost, 12U);
    EXPECT_THAT(csv, HasSubstr(",frames_lost;gyro_warmup\n"));
    std::ostringstream ao;
    std::ostringstream ae;
    const std::vector<std::string> analyze{"analyze", (out / "raw.csv").string(), "--station",
                                           station.string(), "--json"};
    ASSERT_EQ(run(analyze, ao, ae), kExitOk) << ae.str();
    const json a = json::parse(ao.str());
    int a_warmup = 0;
    int a_lost = 0;
    for (const auto& f : a["flags"]) {
        a_warmup += f["code"] == "gyro_warmup" ? 1 : 0;
        a_lost += f["code"] == "frames_lost" ? 1 : 0;
    }
    EXPECT_EQ(a_warmup, 1);
    EXPECT_EQ(a_lost, 12);

    const std::string text = pdf_text(out / "certificate.pdf");
    // In plain words, with the reading and the procedure's line (issue 12), both languages.
    EXPECT_THAT(text, HasSubstr("仪器处于预热状态 instrument still warming up — 读数 reading 1 "
                                "(procedure position-deviation.yaml, line"));
    EXPECT_THAT(text, HasSubstr("陀螺数据帧丢失 gyro data frames lost — 读数 reading 12 "
                                "(procedure position-deviation.yaml, line"));
    EXPECT_THAT(text, HasSubstr("10 gyro frame(s) lost in the DAQ's sequence"));
    // Page 1 lists them by kind with their readings, as deviations from the method (issue
    // 23.5: plain words, no raw.csv lines).
    const std::string page1 = test::pdf_text(out / "certificate.pdf", 1, 1);
    EXPECT_THAT(page1, HasSubstr("Deviations from the method"));
    EXPECT_THAT(page1, HasSubstr("gyro data frames lost × 12 (读数 readings 1, 2, 3, 4, 5, 6, 7, "
                                 "8, 9, 10, 11, 12)"));
    EXPECT_THAT(page1, HasSubstr("instrument still warming up × 1 (读数 readings 1)"));
}

}  // namespace
}  // namespace gyrocal::cli
