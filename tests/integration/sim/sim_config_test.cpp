#include "gyrocal/sim/sim_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::sim {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& p) {
    try {
        load_sim_config(p);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected InputError";
    return {};
}

TEST(SimConfig, TheShippedConfigLoads) {
    const SimConfig c = load_sim_config(std::string{GYROCAL_SOURCE_DIR} + "/config/sim.yaml");
    EXPECT_EQ(c.params.site.latitude_deg, 40.0);
    EXPECT_EQ(c.params.gyro.k_nominal, 2768.0);
    EXPECT_EQ(c.params.turntable.accel_deg_s2, 120.0);
    EXPECT_EQ(c.params.gyro.compensation.mode, EarthCompensation::Mode::tracking);
    EXPECT_EQ(c.servers.can_carrier, "unix");
    EXPECT_TRUE(std::filesystem::exists(c.servers.turntable_map));
    EXPECT_TRUE(std::filesystem::exists(c.servers.gyro_can_layout));
    EXPECT_TRUE(std::filesystem::exists(c.servers.env_map));
}

TEST(SimConfig, UnknownKeysAndBadValuesNameTheirPlace) {
    gyrocal::test::TempDir dir;
    const auto p = dir.write("s.yaml",
                             "sim:\n"
                             "  gyro:\n"
                             "    tilt_degs: 0.1\n"
                             "    k_nominal: lots\n"
                             "  turntable:\n"
                             "    accel_deg_s2: -5\n"
                             "  servers:\n"
                             "    bind: 0.0.0.0\n");
    const std::string e = error_of(p);
    EXPECT_THAT(e, HasSubstr(":3:5: sim.gyro.tilt_degs: unknown key"));
    EXPECT_THAT(e, HasSubstr(":4:16: sim.gyro.k_nominal: expected a number, got 'lots'"));
    EXPECT_THAT(e, HasSubstr(":6:19: sim.turntable.accel_deg_s2: value -5 out of range"));
    EXPECT_THAT(e, HasSubstr(":8:11: sim.servers.bind: the simulator serves loopback only"));
}

TEST(SimConfig, InitialFaultsPerLinkAndPhysical) {
    gyrocal::test::TempDir dir;
    const auto p = dir.write("s.yaml",
                             "sim:\n"
                             "  faults:\n"
                             "    modbus_tcp: { drop_replies: 2, delay_ms: 40 }\n"
                             "    can: { lose_frames: 5, error_frames: 1 }\n"
                             "    counter_before_wrap: 100\n"
                             "    temperature_excursion: { delta_c: 1.5, ramp_s: 10, hold_s: 60 }\n"
                             "    estop_pressed: true\n");
    const SimConfig c = load_sim_config(p);
    EXPECT_EQ(c.faults.links.at("modbus_tcp").drop_replies, 2);
    EXPECT_EQ(c.faults.links.at("modbus_tcp").delay_ms, 40);
    EXPECT_EQ(c.faults.links.at("can").lose_frames, 5);
    EXPECT_EQ(c.faults.links.at("can").error_frames, 1);
    EXPECT_EQ(c.faults.counter_before_wrap, 100U);
    ASSERT_TRUE(c.faults.temperature_excursion.has_value());
    EXPECT_EQ(c.faults.temperature_excursion->delta, 1.5);
    EXPECT_TRUE(c.faults.estop_pressed);
    EXPECT_THAT(error_of(dir.write("t.yaml", "sim:\n  faults:\n    line: { drops: 1 }\n")),
                HasSubstr(":3:13: sim.faults.line.drops: unknown key"));
}

TEST(SimConfig, MissingSimSectionAndSyntaxErrors) {
    gyrocal::test::TempDir dir;
    EXPECT_THAT(error_of(dir.write("a.yaml", "site: { latitude_deg: 40 }\n")),
                HasSubstr("no sim: section"));
    EXPECT_THAT(error_of(dir.write("b.yaml", "sim: [\n")), HasSubstr("YAML syntax"));
    EXPECT_THAT(error_of(dir.path() / "none.yaml"), HasSubstr("none.yaml: cannot open"));
}

}  // namespace
}  // namespace gyrocal::sim
