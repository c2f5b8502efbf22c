// `gyrocal validate` end to end, in-process: exit codes, the plan, the JSON object.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

const std::string kSim = std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml";
const std::string kProcedures = std::string{GYROCAL_SOURCE_DIR} + "/procedures/clause7/";

using test::gyrocal;
using test::Outcome;

TEST(ValidateCommand, ShippedProcedureIsValid) {
    const Outcome o = gyrocal(
        {"validate", "--station", kSim, "--procedure", kProcedures + "position-deviation.yaml"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("12 runs, 12 readings"));
    EXPECT_THAT(o.out, HasSubstr("7.4/rate=60/pointing=up/repeat=1/stop=360"));
    // 830.248996 s by hand (tests/unit/engine/procedures_test.cpp), printed to 0.1 s.
    EXPECT_THAT(o.out, HasSubstr("estimated_duration_s 830.2"));
    EXPECT_TRUE(o.err.empty()) << o.err;
}

TEST(ValidateCommand, JsonObject) {
    const Outcome o = gyrocal({"validate", "--station", kSim, "--procedure",
                               kProcedures + "position-deviation.yaml", "--json"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const json j = json::parse(o.out);
    EXPECT_EQ(j["valid"], true);
    EXPECT_NEAR(j["estimated_duration_s"].get<double>(), 830.248996, 1e-5);
    EXPECT_EQ(j["runs"].size(), 12U);
    EXPECT_EQ(j["readings"], 12);
    EXPECT_TRUE(j["errors"].empty());
    EXPECT_EQ(j["runs"][0]["key"], "7.4/rate=60/pointing=up/repeat=1/stop=30");
    EXPECT_EQ(j["station"]["max_rate_deg_s"], 300.0);
}

TEST(ValidateCommand, ErrorsExitTwoWithTheirLocations) {
    test::TempDir dir;
    // Line 4: "      - move_to: { angle: 30 deg, rate: 60 }": the bare 60 is at column 41.
    const auto p = dir.write("bad.yaml", R"(procedure: bad
steps:
  - run:
      - move_to: { angle: 30 deg, rate: 60 }
      - wobble: 1
)");
    const Outcome text = gyrocal({"validate", "--station", kSim, "--procedure", p.string()});
    EXPECT_EQ(text.code, kExitBadInput);
    EXPECT_THAT(text.err, HasSubstr(p.string() + ":4:41: steps[0].run[0].move_to.rate:"));
    EXPECT_THAT(text.err, HasSubstr(p.string() + ":5:9:"));
    EXPECT_THAT(text.out, HasSubstr("invalid: 2 error(s)"));

    const Outcome o = gyrocal({"validate", "--station", kSim, "--procedure", p.string(), "--json"});
    EXPECT_EQ(o.code, kExitBadInput);
    const json j = json::parse(o.out);
    EXPECT_EQ(j["valid"], false);
    ASSERT_EQ(j["errors"].size(), 2U);
    EXPECT_EQ(j["errors"][0]["file"], p.string());
    EXPECT_EQ(j["errors"][0]["line"], 4);
    EXPECT_EQ(j["errors"][0]["column"], 41);
    EXPECT_EQ(j["errors"][0]["field"], "steps[0].run[0].move_to.rate");
    EXPECT_THAT(j["errors"][0]["message"].get<std::string>(), HasSubstr("bare number"));
    EXPECT_EQ(j["errors"][1]["line"], 5);
}

TEST(ValidateCommand, StationLimitsFromTheTurntableSection) {
    test::TempDir dir;
    // A real station without a sim: section: its table turns at most 50 °/s, so 7.4's
    // 60 °/s is a breach (and $max_rate returns at 50 °/s).
    const auto station = dir.write("lab.yaml", R"(turntable:
  mpe_arcsec: 0.1
  max_rate_deg_s: 50
  accel_deg_s2: 100
  pointing_time_s: 600
  motorised_pointing: false
  driver: { type: serial-turntable, device: /dev/ttyUSB0 }
gyro:
  driver: { type: serial-gyro, device: /dev/ttyUSB1 }
)");
    const Outcome o = gyrocal({"validate", "--station", station.string(), "--procedure",
                               kProcedures + "position-deviation.yaml", "--json"});
    EXPECT_EQ(o.code, kExitBadInput);
    const json j = json::parse(o.out);
    EXPECT_EQ(j["station"]["max_rate_deg_s"], 50.0);
    EXPECT_EQ(j["station"]["motorised_pointing"], false);
    ASSERT_FALSE(j["errors"].empty());
    EXPECT_THAT(j["errors"][0]["message"].get<std::string>(),
                HasSubstr("beyond the station's maximum rate of 50 deg/s"));
}

TEST(ValidateCommand, TheStationIsCheckedWholeWithItsDrivers) {
    // The checker behind gyrocald's start: the devices are made (none connected), so a driver
    // parameter out of range is an error. Line 4, "  driver: { type: serial-gyro, " is 31
    // characters and "counter_bits: " 14: the value starts at column 46.
    test::TempDir dir;
    const auto station = dir.write("lab.yaml", R"(turntable:
  driver: { type: serial-turntable, device: /dev/ttyUSB0 }
gyro:
  driver: { type: serial-gyro, counter_bits: 24, device: /dev/ttyUSB1 }
)");
    const Outcome o = gyrocal({"validate", "--station", station.string(), "--procedure",
                               kProcedures + "position-deviation.yaml"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr(station.string() + ":4:46: gyro.driver.counter_bits"));
    EXPECT_TRUE(o.out.empty());
    // A station without its devices cannot run a procedure.
    const auto bare = dir.write("bare.yaml", "turntable: { mpe_arcsec: 0.1 }\n");
    const Outcome b = gyrocal({"validate", "--station", bare.string(), "--procedure",
                               kProcedures + "position-deviation.yaml"});
    EXPECT_EQ(b.code, kExitBadInput);
    EXPECT_THAT(b.err, HasSubstr("gyro: the station has no gyro: section with a driver:"));
}

TEST(ValidateCommand, UsageAndStationErrors) {
    EXPECT_EQ(gyrocal({"validate", "--station", kSim}).code, kExitBadInput);
    EXPECT_EQ(gyrocal({"validate", "--procedure", "x.yaml", "--station", kSim, "--bogus"}).code,
              kExitBadInput);
    test::TempDir dir;
    const auto station = dir.write("typo.yaml", "turntable:\n  max_rate_dps: 50\n");
    const Outcome o = gyrocal({"validate", "--station", station.string(), "--procedure",
                               kProcedures + "position-deviation.yaml"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("typo.yaml:2:3: turntable.max_rate_dps: unknown key"));
    EXPECT_TRUE(o.out.empty());
    const Outcome missing =
        gyrocal({"validate", "--station", kSim, "--procedure", dir.path().string() + "/nope.yaml"});
    EXPECT_EQ(missing.code, kExitBadInput);
    EXPECT_THAT(missing.err, HasSubstr("cannot open"));
}

}  // namespace
}  // namespace gyrocal::cli
