// The gyrocal-serial plugin loaded through PluginRegistry from the build tree: its factories,
// a device created from station YAML that works against the sim, and parameter errors at
// file:line:column.

#include <gtest/gtest.h>

#include <chrono>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "quiet_params.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

const std::string kPlugin = std::string{GYROCAL_PLUGIN_BUILD_DIR} + "/gyrocal-serial.so";

std::vector<std::string> diagnostics_of(DiagnosticSink& sink) {
    std::vector<std::string> out;
    try {
        sink.throw_if_any();
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            out.push_back(d.describe());
        }
    }
    return out;
}

TEST(SerialPlugin, LoadsWithItsThreeFactories) {
    PluginRegistry registry;
    auto r = registry.load(kPlugin);
    ASSERT_TRUE(r.ok()) << r.error().describe();
    const FactoryInfo* table = registry.find("serial-turntable");
    const FactoryInfo* gyro = registry.find("serial-gyro");
    const FactoryInfo* trigger = registry.find("modem-trigger");
    ASSERT_NE(table, nullptr);
    ASSERT_NE(gyro, nullptr);
    ASSERT_NE(trigger, nullptr);
    EXPECT_EQ(table->kind, DeviceKind::turntable);
    EXPECT_EQ(gyro->kind, DeviceKind::gyro);
    EXPECT_EQ(trigger->kind, DeviceKind::trigger);
    EXPECT_EQ(table->plugin, "gyrocal-serial");
    EXPECT_NE(gyro->parameters.find("counter_bits"), std::string::npos);
}

TEST(SerialPlugin, CreatesATurntableThatWorksAgainstTheSim) {
    VirtualClock clock;
    sim::SimStation station{sim::test::quiet_params(), clock};
    sim::LinkFaults faults;
    sim::LineTurntableServer server{station, faults};
    server.start();

    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    HostContext host;
    host.clock = &clock;
    FactoryArgs args;
    args.instance = "turntable";
    args.file = "station.yaml";
    args.params = parse_yaml("type: serial-turntable\ndevice: " + server.endpoint() +
                                 "\nbaud: 115200\ntimeout_ms: 200\n",
                             args.file);
    args.host = &host;
    DiagnosticSink sink;
    auto device = registry.create("serial-turntable", DeviceKind::turntable, args,
                                  {"station.yaml", 1, 7}, sink);
    ASSERT_NE(device, nullptr) << diagnostics_of(sink).front();
    auto* table = dynamic_cast<Turntable*>(device.get());
    ASSERT_NE(table, nullptr);
    ASSERT_TRUE(table->connect().ok());
    ASSERT_TRUE(table->activate().ok());
    ASSERT_TRUE(table->move_to(Angle::degrees(90.0), AngularRate::deg_per_s(60.0)).ok());
    clock.sleep_for(2s);  // 0.5 s + 1 s + 0.5 s at 120 °/s²
    auto p = table->position();
    ASSERT_TRUE(p.ok());
    EXPECT_NEAR(p.value().angle.deg(), 90.0, 1e-9);
    table->disconnect();
    device.reset();
    server.stop();
}

TEST(SerialPlugin, ParameterErrorsAreReportedAtFileLineColumn) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    VirtualClock clock;
    HostContext host;
    host.clock = &clock;
    FactoryArgs args;
    args.instance = "gyro";
    args.file = "station.yaml";
    // Line 1 type (skipped), 2 baud, 3 counter_bits, 4 a typo; no device.
    args.params = parse_yaml(
        "type: serial-gyro\n"
        "baud: 12345\n"
        "counter_bits: 24\n"
        "timout_ms: 100\n",
        args.file);
    args.host = &host;
    DiagnosticSink sink;
    auto device =
        registry.create("serial-gyro", DeviceKind::gyro, args, {"station.yaml", 1, 7}, sink);
    EXPECT_EQ(device, nullptr);
    const auto d = diagnostics_of(sink);
    ASSERT_EQ(d.size(), 4U) << ::testing::PrintToString(d);
    // Values start after "baud: " and "counter_bits: " (column 7 and 15); the unknown key at
    // column 1 of line 4; the missing device at the mapping itself (line 1, column 1).
    const std::vector<std::string> expected = {
        "station.yaml:1:1: gyro.driver.device: missing: the serial device path is required",
        "station.yaml:2:7: gyro.driver.baud: unsupported baud rate 12345 (1200, 2400, 4800, "
        "9600, 19200, 38400, 57600, 115200, 230400)",
        "station.yaml:3:15: gyro.driver.counter_bits: must be 16 or 32, got 24",
        "station.yaml:4:1: gyro.driver.timout_ms: unknown key",
    };
    EXPECT_EQ(d, expected);
}

TEST(SerialPlugin, AKindMismatchIsRefused) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    VirtualClock clock;
    HostContext host;
    host.clock = &clock;
    FactoryArgs args;
    args.instance = "gyro";
    args.file = "station.yaml";
    args.params = parse_yaml("type: serial-turntable\ndevice: /dev/null\n", args.file);
    args.host = &host;
    DiagnosticSink sink;
    auto device =
        registry.create("serial-turntable", DeviceKind::gyro, args, {"station.yaml", 1, 7}, sink);
    EXPECT_EQ(device, nullptr);
    EXPECT_EQ(sink.size(), 1U);
}

}  // namespace
}  // namespace gyrocal::drivers
