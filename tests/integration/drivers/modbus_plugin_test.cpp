// The gyrocal-modbus plugin loaded from the build tree through PluginRegistry: devices from
// YAML parameters, and parameter errors at file:line:column.

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <algorithm>
#include <chrono>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "modbus_test_support.hpp"

namespace gyrocal::drivers::modbus {
namespace {

using namespace std::chrono_literals;

class ModbusPluginTest : public ::testing::Test {
  protected:
    void SetUp() override {
        auto r = registry_.load(std::string{GYROCAL_TEST_PLUGIN_DIR} + "/gyrocal-modbus.so");
        ASSERT_TRUE(r) << r.error().describe();
        host_.clock = &clock_;
        host_.config_dir = std::string{GYROCAL_SOURCE_DIR} + "/config";
    }
    // Creates the `turntable` device of a station file's text; diagnostics into `sink`.
    std::unique_ptr<Device> create(const std::string& text, DiagnosticSink& sink,
                                   const std::string& type = "modbus-turntable",
                                   DeviceKind kind = DeviceKind::turntable) {
        const YAML::Node doc = parse_yaml(text, "station.yaml");
        FactoryArgs args{"turntable", doc["turntable"]["driver"], "station.yaml", &host_};
        return registry_.create(type, kind, args, {"station.yaml", 2, 5}, sink);
    }
    static std::vector<Diagnostic> diagnostics(DiagnosticSink& sink) {
        try {
            sink.throw_if_any();
        } catch (const InputError& e) {
            return e.diagnostics();
        }
        return {};
    }

    VirtualClock clock_;
    HostContext host_;
    PluginRegistry registry_;
};

TEST_F(ModbusPluginTest, ListsBothTypes) {
    const FactoryInfo* table = registry_.find("modbus-turntable");
    ASSERT_NE(table, nullptr);
    EXPECT_EQ(table->kind, DeviceKind::turntable);
    EXPECT_EQ(table->plugin, "gyrocal-modbus");
    EXPECT_NE(table->parameters.find("register_map:"), std::string::npos);
    const FactoryInfo* env = registry_.find("modbus-env");
    ASSERT_NE(env, nullptr);
    EXPECT_EQ(env->kind, DeviceKind::environment);
}

TEST_F(ModbusPluginTest, TurntableFromYamlMovesTheSimTable) {
    sim::SimStation station(sim::test::quiet_params(), clock_);
    sim::TurntableRegisters regs(
        station, protocol::load_register_map(test::kMaps + "turntable-modbus.yaml"));
    sim::LinkFaults faults;
    auto server = sim::ModbusServer::tcp(regs, faults, "127.0.0.1", 0);
    server->start();
    DiagnosticSink sink;
    auto device = create(R"(turntable:
  driver:
    type: modbus-turntable
    transport: tcp
    host: 127.0.0.1
    port: )" + std::to_string(server->port()) +
                             R"(
    unit_id: 1
    register_map: protocols/turntable-modbus.yaml
    response_timeout_ms: 200
    retries: 2
    reconnect_backoff_ms: 50
    poll_interval_ms: 5
)",
                         sink);
    ASSERT_NE(device, nullptr) << (sink.empty() ? "" : diagnostics(sink)[0].describe());
    // The registry checked the kind, so this is a Turntable.
    auto& table = static_cast<Turntable&>(*device);
    ASSERT_TRUE(table.connect());
    ASSERT_TRUE(table.activate());
    ASSERT_TRUE(table.move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)));
    clock_.sleep_for(2s);  // 0.5 s + 1 s + 0.5 s, as in the driver's own test
    auto p = table.position();
    ASSERT_TRUE(p) << p.error().describe();
    EXPECT_NEAR(p.value().angle.deg(), 90.0, 1e-9);
    EXPECT_NEAR(station.truth().table_position_deg, 90.0, 1e-9);
    EXPECT_NE(table.axis_pointer(), nullptr);
    EXPECT_NE(table.position_latch(), nullptr);
    table.disconnect();
    device.reset();
    server->stop();
}

TEST_F(ModbusPluginTest, BadParametersAreReportedAtLineAndColumn) {
    DiagnosticSink sink;
    // Line 3 opens the driver mapping at column 5; no register_map anywhere.
    auto device = create(R"(turntable:
  driver:
    type: modbus-turntable
    transport: tcp
    port: 70000
    retries: many
    baud: 9600
    parity: X
)",
                         sink);
    EXPECT_EQ(device, nullptr);
    std::vector<std::string> got;
    for (const auto& d : diagnostics(sink)) {
        got.push_back(d.describe());
    }
    const auto has = [&](const std::string& prefix) {
        return std::any_of(got.begin(), got.end(),
                           [&](const std::string& g) { return g.rfind(prefix, 0) == 0; });
    };
    // "    port: 70000": the value starts at column 11; "    retries: many" at column 14;
    // baud and parity belong to rtu: unknown keys for tcp, at their keys' column 5.
    EXPECT_TRUE(has("station.yaml:5:11: turntable.driver.port")) << ::testing::PrintToString(got);
    EXPECT_TRUE(has("station.yaml:6:14: turntable.driver.retries"))
        << ::testing::PrintToString(got);
    EXPECT_TRUE(has("station.yaml:7:5: turntable.driver.baud")) << ::testing::PrintToString(got);
    EXPECT_TRUE(has("station.yaml:8:5: turntable.driver.parity")) << ::testing::PrintToString(got);
    EXPECT_TRUE(has("station.yaml:3:5: turntable.driver.register_map"))
        << ::testing::PrintToString(got);
    EXPECT_EQ(got.size(), 5U) << ::testing::PrintToString(got);
}

TEST_F(ModbusPluginTest, RtuNeedsADeviceAndAValidParity) {
    DiagnosticSink sink;
    auto device = create(R"(turntable:
  driver:
    type: modbus-env
    parity: X
    register_map: protocols/env-modbus.yaml
)",
                         sink, "modbus-env", DeviceKind::environment);
    EXPECT_EQ(device, nullptr);
    const auto d = diagnostics(sink);
    ASSERT_EQ(d.size(), 2U);
    // modbus-env defaults to rtu: `device` is missing (reported at the mapping, 3:5), and
    // "    parity: X" has its value at column 13.
    EXPECT_EQ(d[0].where.line, 3);
    EXPECT_EQ(d[0].where.column, 5);
    EXPECT_EQ(d[0].field, "turntable.driver.device");
    EXPECT_EQ(d[1].where.line, 4);
    EXPECT_EQ(d[1].where.column, 13);
    EXPECT_EQ(d[1].field, "turntable.driver.parity");
}

TEST_F(ModbusPluginTest, MissingRegisterMapFileNamesIt) {
    DiagnosticSink sink;
    auto device = create(R"(turntable:
  driver:
    type: modbus-turntable
    register_map: protocols/no-such-map.yaml
)",
                         sink);
    EXPECT_EQ(device, nullptr);
    const auto d = diagnostics(sink);
    ASSERT_FALSE(d.empty());
    // "    register_map: protocols/…": the value at line 4, column 19.
    EXPECT_EQ(d[0].where.describe(), "station.yaml:4:19");
    bool names_file = false;
    for (const auto& x : d) {
        names_file = names_file || x.describe().find("no-such-map.yaml") != std::string::npos;
    }
    EXPECT_TRUE(names_file);
}

TEST_F(ModbusPluginTest, MapLackingTurntableFieldsIsRefused) {
    DiagnosticSink sink;
    // The environment sensor's map (temperature_c, humidity_pct, status) has only one of the
    // turntable's fields: status.
    auto device = create(R"(turntable:
  driver:
    type: modbus-turntable
    register_map: protocols/env-modbus.yaml
)",
                         sink);
    EXPECT_EQ(device, nullptr);
    // One diagnostic per missing required field: the 8 required (status, position_deg,
    // command_result, command_ack, cmd_target_deg, cmd_rate_deg_s, cmd_code, cmd_seq) less
    // status = 7.
    EXPECT_EQ(diagnostics(sink).size(), 7U);
}

// A station's turntable whose controller is not there, made the way the daemon makes it
// (load_station_devices with the station's log): its failures reach the host's log under the
// station's and the role's name (at debug level: each connect returns its failure), and a
// connect retried every 20 ms for a second gives the rate limit's 3 lines (3 a key in 10 s by
// default), then the summary once the window ends.
TEST_F(ModbusPluginTest, AStationsTurntableLogsToTheHostsLogUnderItsRole) {
    auto serial = registry_.load(std::string{GYROCAL_TEST_PLUGIN_DIR} + "/gyrocal-serial.so");
    ASSERT_TRUE(serial) << serial.error().describe();
    const std::string file = std::string{GYROCAL_TEST_DATA_DIR} + "/unplugged-station.yaml";
    const StationDocument station{file, std::string{GYROCAL_SOURCE_DIR} + "/config",
                                  load_yaml_file(file)};
    auto lines = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(100);
    auto log = std::make_shared<spdlog::logger>("bay-2", lines);
    log->set_level(spdlog::level::debug);
    StationDevices devices = load_station_devices(station, registry_, clock_, log);
    for (int i = 0; i < 50; ++i) {
        EXPECT_FALSE(devices.turntable->connect());
        clock_.sleep_for(20ms);
    }
    const auto text = [](const spdlog::details::log_msg_buffer& m) {
        return std::string{m.payload.data(), m.payload.size()};
    };
    auto logged = lines->last_raw();
    ASSERT_EQ(logged.size(), 3U);
    for (const auto& m : logged) {
        EXPECT_EQ(std::string(m.logger_name.data(), m.logger_name.size()), "bay-2.turntable");
        EXPECT_EQ(m.level, spdlog::level::debug);
        EXPECT_EQ(text(m).rfind("cannot open rtu /nonexistent/ttyUSB9 ", 0), 0U) << text(m);
    }
    clock_.sleep_for(9s);  // 10 s after the first line: the window has ended
    EXPECT_FALSE(devices.turntable->connect());
    logged = lines->last_raw();
    ASSERT_EQ(logged.size(), 5U);
    EXPECT_EQ(text(logged[3]).rfind("suppressed 47 similar lines in 10 s; the last: cannot open "
                                    "rtu /nonexistent/ttyUSB9 ",
                                    0),
              0U)
        << text(logged[3]);
}

}  // namespace
}  // namespace gyrocal::drivers::modbus
