// gyrocal-can.so through the PluginRegistry: both types and their parameter errors, then the
// gyro and the SYNC trigger over the unix carrier of the simulator (its socket path), as a
// station config would make them.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "quiet_params.hpp"
#include "temp_file.hpp"

namespace gyrocal::drivers {
namespace {

using namespace std::chrono_literals;

const std::filesystem::path kPlugin =
    std::filesystem::path{GYROCAL_PLUGIN_BUILD_DIR} / "gyrocal-can.so";

struct Made {
    std::unique_ptr<Device> device;
    std::vector<Diagnostic> diagnostics;
};

Made make(const PluginRegistry& registry, std::string_view type, DeviceKind kind,
          const std::string& yaml, HostContext& host, const std::string& instance = "gyro") {
    FactoryArgs args{instance, parse_yaml(yaml, "station.yaml"), "station.yaml", &host};
    DiagnosticSink sink;
    Made m;
    m.device = registry.create(type, kind, args, {"station.yaml", 1, 1}, sink);
    try {
        sink.throw_if_any();
    } catch (const InputError& e) {
        m.diagnostics = e.diagnostics();
    }
    return m;
}

TEST(CanPlugin, ListsBothTypes) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    const FactoryInfo* gyro = registry.find("socketcan-gyro");
    const FactoryInfo* sync = registry.find("can-sync-trigger");
    ASSERT_NE(gyro, nullptr);
    ASSERT_NE(sync, nullptr);
    EXPECT_EQ(gyro->kind, DeviceKind::gyro);
    EXPECT_EQ(sync->kind, DeviceKind::trigger);
    EXPECT_EQ(gyro->plugin, "gyrocal-can");
    EXPECT_NE(gyro->parameters.find("poll_interval_ms"), std::string::npos);
}

TEST(CanPlugin, ParameterErrorsAreLocated) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    VirtualClock clock;
    HostContext host;
    host.clock = &clock;
    host.config_dir = GYROCAL_SOURCE_DIR "/config";
    // Line 2: the unix carrier without its path (reported at the mapping, 1:1); line 3 col 1:
    // an unknown key; line 4 col 13: 0 is below timeout_ms's minimum of 1.
    const auto m = make(registry, "socketcan-gyro", DeviceKind::gyro,
                        "type: socketcan-gyro\n"
                        "carrier: unix\n"
                        "baud: 9600\n"
                        "timeout_ms: 0\n",
                        host);
    EXPECT_EQ(m.device, nullptr);
    ASSERT_EQ(m.diagnostics.size(), 3U);
    bool path = false;
    bool baud = false;
    bool timeout = false;
    for (const auto& d : m.diagnostics) {
        if (d.field == "gyro.driver.path") {
            path = d.where.line == 1 && d.where.column == 1;
        }
        if (d.field == "gyro.driver.baud") {
            baud = d.where.line == 3 && d.where.column == 1 &&
                   d.message.find("unknown") != std::string::npos;
        }
        if (d.field == "gyro.driver.timeout_ms") {
            timeout = d.where.line == 4 && d.where.column == 13;
        }
    }
    EXPECT_TRUE(path && baud && timeout);
}

TEST(CanPlugin, ABadLayoutFileIsReportedAtItsLine) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    gyrocal::test::TempDir dir;
    dir.write("layout.yaml", "sample_id: 0x181\ncounter_bits: 24\n");
    VirtualClock clock;
    HostContext host;
    host.clock = &clock;
    host.config_dir = dir.path();
    const auto m = make(registry, "can-sync-trigger", DeviceKind::trigger,
                        "type: can-sync-trigger\ncarrier: unix\npath: can.sock\n"
                        "layout: layout.yaml\n",
                        host, "trigger");
    EXPECT_EQ(m.device, nullptr);
    // "counter_bits: " is 14 characters: the bad value is at line 2, column 15 of the layout.
    bool located = false;
    for (const auto& d : m.diagnostics) {
        located = located || (d.where.file == (dir.path() / "layout.yaml").string() &&
                              d.where.line == 2 && d.where.column == 15);
    }
    EXPECT_TRUE(located);
}

TEST(CanPlugin, GyroAndSyncTriggerOverTheUnixCarrier) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kPlugin).ok());
    VirtualClock clock;
    sim::SimStation station(sim::test::quiet_params(), clock);
    sim::LinkFaults faults;
    gyrocal::test::TempDir dir;
    const std::string socket = (dir.path() / "can0.sock").string();
    auto server = sim::CanGyroServer::unix_socket(station, faults, {}, socket);
    server->start();

    // The layout resolves against the config directory, the socket path is absolute.
    HostContext host;
    host.clock = &clock;
    host.config_dir = GYROCAL_SOURCE_DIR "/config";
    auto g = make(registry, "socketcan-gyro", DeviceKind::gyro,
                  "type: socketcan-gyro\ncarrier: unix\npath: " + socket +
                      "\nlayout: protocols/gyro-can.yaml\ntimeout_ms: 1000\npoll_interval_ms: 5\n",
                  host);
    auto t = make(registry, "can-sync-trigger", DeviceKind::trigger,
                  "type: can-sync-trigger\ncarrier: unix\npath: " + socket + "\n", host, "trigger");
    ASSERT_TRUE(g.device && t.device);
    auto* gyro = dynamic_cast<GyroDaq*>(g.device.get());
    auto* trigger = dynamic_cast<TriggerTimer*>(t.device.get());
    ASSERT_TRUE(gyro && trigger);
    ASSERT_TRUE(gyro->connect().ok());
    ASSERT_TRUE(gyro->activate().ok());
    ASSERT_TRUE(trigger->connect().ok());
    ASSERT_TRUE(trigger->activate().ok());

    ASSERT_TRUE(gyro->zero().ok());
    ASSERT_TRUE(station.move_to(30.0, 60.0).ok());
    clock.sleep_for(2s);  // the 30° move takes 1 s (0.5 s at 120 °/s² each way)
    const auto fired = trigger->fire();
    ASSERT_TRUE(fired.ok());
    EXPECT_EQ(fired.value().id, 1U);  // the first trigger of a TriggerTimer
    EXPECT_EQ(fired.value().t, clock.now());

    // The SYNC reached the simulated DAQ, which latched the table (id 1) and a gyro sample.
    const auto s = gyro->read_latched(1, 1s);
    ASSERT_TRUE(s.ok()) << s.error().describe();
    EXPECT_EQ(s.value().counts, 83040);  // 30° · 2768
    EXPECT_NEAR(s.value().angle.deg(), 30.0, 1e-9);
    const auto latch = station.table_latch();
    ASSERT_TRUE(latch.has_value());
    EXPECT_EQ(latch->trigger_id, 1U);
    EXPECT_NEAR(latch->position_deg, 30.0, 1e-9);

    // A train of 3 at 0.5 s: ids 2, 3, 4, 1 s of station time from the first to the last.
    const auto t0 = clock.now();
    const auto train = trigger->fire_train(3, 0.5s);
    ASSERT_TRUE(train.ok());
    ASSERT_EQ(train.value().size(), 3U);
    EXPECT_EQ(train.value()[2].id, 4U);
    EXPECT_DOUBLE_EQ(seconds_between(t0, train.value()[2].t), 1.0);
    const auto last = gyro->read_latched(4, 1s);
    ASSERT_TRUE(last.ok()) << last.error().describe();
    EXPECT_EQ(station.table_latch()->trigger_id, 4U);
    server->stop();
}

}  // namespace
}  // namespace gyrocal::drivers
