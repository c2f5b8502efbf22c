#include "gyrocal/sim/sim_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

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
    EXPECT_EQ(c.faults.links[Link::modbus_tcp]->drop_replies, 2);
    EXPECT_EQ(c.faults.links[Link::modbus_tcp]->delay_ms, 40);
    EXPECT_EQ(c.faults.links[Link::can]->lose_frames, 5);
    EXPECT_EQ(c.faults.links[Link::can]->error_frames, 1);
    EXPECT_EQ(c.faults.counter_before_wrap, 100U);
    ASSERT_TRUE(c.faults.temperature_excursion.has_value());
    EXPECT_EQ(c.faults.temperature_excursion->delta, 1.5);
    EXPECT_TRUE(c.faults.estop_pressed);
    EXPECT_THAT(error_of(dir.write("t.yaml", "sim:\n  faults:\n    line: { drops: 1 }\n")),
                HasSubstr(":3:13: sim.faults.line.drops: unknown key"));
}

// Every link of the table (sim/links) is a key of sim.servers and of sim.faults, and only
// those: the names are spelled here as the station file's documentation has them.
TEST(SimConfig, EveryLinkIsAServerAndAFaultKey) {
    gyrocal::test::TempDir dir;
    const auto p = dir.write("s.yaml",
                             "sim:\n"
                             "  servers:\n"
                             "    modbus_tcp: { enabled: false }\n"
                             "    modbus_rtu: { enabled: false }\n"
                             "    line: { enabled: false }\n"
                             "    serial_gyro: { enabled: true }\n"
                             "    env_rtu: { enabled: false }\n"
                             "    can: { enabled: false }\n"
                             "  faults:\n"
                             "    modbus_tcp: { drop_replies: 1 }\n"
                             "    modbus_rtu: { drop_replies: 2 }\n"
                             "    line: { drop_replies: 3 }\n"
                             "    serial_gyro: { drop_replies: 4 }\n"
                             "    env_rtu: { drop_replies: 5 }\n"
                             "    can: { drop_replies: 6 }\n");
    const SimConfig c = load_sim_config(p);
    int expected_drops = 0;
    for (const Link link : {Link::modbus_tcp, Link::modbus_rtu, Link::line, Link::serial_gyro,
                            Link::env_rtu, Link::can}) {
        ++expected_drops;
        EXPECT_EQ(c.servers.enabled[link], link == Link::serial_gyro) << link_name(link);
        ASSERT_TRUE(c.faults.links[link].has_value()) << link_name(link);
        EXPECT_EQ(c.faults.links[link]->drop_replies, expected_drops) << link_name(link);
    }
    EXPECT_THAT(error_of(dir.write("t.yaml", "sim:\n  servers:\n    usb: { enabled: true }\n")),
                HasSubstr(":3:5: sim.servers.usb: unknown key"));
}

TEST(SimConfig, RunScopedIsOffUnlessAsked) {
    gyrocal::test::TempDir dir;
    EXPECT_FALSE(load_sim_config(dir.write("a.yaml", "sim: { seed: 3 }\n")).params.run_scoped);
    EXPECT_TRUE(
        load_sim_config(dir.write("b.yaml", "sim:\n  run_scoped: true\n")).params.run_scoped);
    const std::string e = error_of(dir.write("c.yaml",
                                             "sim:\n"
                                             "  run_scoped: maybe\n"
                                             "  runscoped: true\n"));
    EXPECT_THAT(e, HasSubstr(":2:15: sim.run_scoped: expected true or false, got 'maybe'"));
    EXPECT_THAT(e, HasSubstr(":3:3: sim.runscoped: unknown key"));
}

TEST(SimConfig, ExcursionsStartAtTheirScheduledTime) {
    gyrocal::test::TempDir dir;
    const auto p = dir.write(
        "s.yaml",
        "sim:\n"
        "  environment: { temperature_drift_c_h: 0, temperature_swing_c: 0,"
        " humidity_drift_pct_h: 0 }\n"
        "  faults:\n"
        "    temperature_excursion: { start_s: 100, delta_c: 2, ramp_s: 60, hold_s: 600 }\n"
        "    humidity_excursion: { start_s: 1000, delta_pct: -10, ramp_s: 100, hold_s: 50 }\n");
    const SimConfig c = load_sim_config(p);
    ASSERT_TRUE(c.faults.humidity_excursion.has_value());
    EXPECT_EQ(c.faults.humidity_excursion->start_s, 1000.0);
    VirtualClock clock;
    SimStation station(c.params, clock);
    schedule_faults(station, c.faults);
    const auto at = [&](double t_s) {
        clock.advance_to(Clock::time_point{std::chrono::milliseconds{std::lround(t_s * 1000)}});
        return station.environment();
    };
    // A linear trapezoid on a flat 20 °C / 45 %RH laboratory. Temperature: up by 2 °C over
    // [100, 160] s, held to 760 s, down by 820 s.
    EXPECT_DOUBLE_EQ(at(99.0).temperature_c, 20.0);   // before the start
    EXPECT_DOUBLE_EQ(at(130.0).temperature_c, 21.0);  // 30 of 60 s up the ramp: 20 + 2·0.5
    EXPECT_DOUBLE_EQ(at(400.0).temperature_c, 22.0);  // holding
    // Humidity: down by 10 %RH over [1000, 1100] s, held to 1150 s, back up by 1250 s.
    EXPECT_DOUBLE_EQ(at(1000.0).temperature_c, 20.0);  // temperature long since back
    EXPECT_DOUBLE_EQ(at(1000.0).humidity_pct, 45.0);
    EXPECT_DOUBLE_EQ(at(1050.0).humidity_pct, 40.0);  // 45 − 10·50/100
    EXPECT_DOUBLE_EQ(at(1120.0).humidity_pct, 35.0);  // holding
    EXPECT_DOUBLE_EQ(at(1175.0).humidity_pct, 37.5);  // 25 s down: 45 − 10·(1 − 25/100)
    EXPECT_DOUBLE_EQ(at(1300.0).humidity_pct, 45.0);
}

TEST(SimConfig, AnExcursionWithoutAStartBeginsAtPowerOn) {
    gyrocal::test::TempDir dir;
    const SimConfig c = load_sim_config(
        dir.write("s.yaml", "sim:\n  faults:\n    temperature_excursion: { delta_c: 1 }\n"));
    ASSERT_TRUE(c.faults.temperature_excursion.has_value());
    EXPECT_EQ(c.faults.temperature_excursion->start_s, 0.0);
    EXPECT_FALSE(c.faults.humidity_excursion.has_value());
}

TEST(SimConfig, LinkLossIsAListOfWindows) {
    gyrocal::test::TempDir dir;
    const SimConfig c = load_sim_config(
        dir.write("s.yaml",
                  "sim:\n"
                  "  faults:\n"
                  "    link_loss:\n"
                  "      - { device: gyro, start_s: 50, duration_s: 10 }\n"
                  "      - { device: environment, start_s: 7.5, duration_s: 0.5 }\n"));
    ASSERT_EQ(c.faults.link_loss.size(), 2U);
    EXPECT_EQ(c.faults.link_loss[0].device, drivers::DeviceKind::gyro);
    EXPECT_EQ(c.faults.link_loss[0].start_s, 50.0);
    EXPECT_EQ(c.faults.link_loss[0].duration_s, 10.0);
    EXPECT_EQ(c.faults.link_loss[1].device, drivers::DeviceKind::environment);
    VirtualClock clock;
    SimStation station(c.params, clock);
    schedule_faults(station, c.faults);
    EXPECT_FALSE(station.link_lost(drivers::DeviceKind::gyro, 49.0));
    EXPECT_TRUE(station.link_lost(drivers::DeviceKind::gyro, 55.0));
    EXPECT_FALSE(station.link_lost(drivers::DeviceKind::gyro, 61.0));
    EXPECT_TRUE(station.link_lost(drivers::DeviceKind::environment, 7.75));

    const std::string e =
        error_of(dir.write("t.yaml",
                           "sim:\n"
                           "  faults:\n"
                           "    link_loss:\n"
                           "      - { device: table, start_s: 5, duration_s: 1 }\n"
                           "      - { device: gyro, start_s: 5 }\n"
                           "      - { device: gyro, start_s: 5, duration_s: 1, every_s: 3 }\n"));
    EXPECT_THAT(e, HasSubstr(":4:19: sim.faults.link_loss[0].device: unknown value 'table'"));
    EXPECT_THAT(e, HasSubstr(":5:9: sim.faults.link_loss[1].duration_s: missing 'duration_s'"));
    EXPECT_THAT(e, HasSubstr(":6:52: sim.faults.link_loss[2].every_s: unknown key"));
    EXPECT_THAT(error_of(dir.write("u.yaml", "sim:\n  faults:\n    link_loss: { device: gyro }\n")),
                HasSubstr(":3:16: sim.faults.link_loss: expected a list"));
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
