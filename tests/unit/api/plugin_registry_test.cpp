// Plugin loading and its refusals, one by one, with small fake plugins built for the test.

#include "gyrocal/api/plugin_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <fstream>

#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "temp_file.hpp"

namespace gyrocal::drivers {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kFakes = GYROCAL_TEST_PLUGIN_DIR;

TEST(PluginRegistry, LoadsAPluginAndListsItsTypes) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kFakes / "good" / "gyrocal-fake.so").ok());
    ASSERT_EQ(registry.factories().size(), 3U);
    const FactoryInfo* info = registry.find("fake-turntable");
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->kind, DeviceKind::turntable);
    EXPECT_EQ(info->plugin, "fake");
    EXPECT_EQ(info->description, "a turntable that does nothing");
}

TEST(PluginRegistry, RefusesAWrongAbiVersion) {
    PluginRegistry registry;
    const auto r = registry.load(kFakes / "wrong_abi" / "gyrocal-fake.so");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.error().message, HasSubstr("plugin ABI version 99, this program needs 5"));
    EXPECT_TRUE(registry.factories().empty());  // nothing half-loaded
}

// other_headers is the fake plugin compiled against a copy of the interface headers in which
// DeviceStats has one member more (tests/unit/api/plugins/CMakeLists.txt), so its stamp is the
// copy's (GYROCAL_OTHER_ABI_STAMP, computed by CMake over the copy) and not this program's.
TEST(PluginRegistry, RefusesAPluginBuiltAgainstOtherInterfaceHeaders) {
    const std::string mine = kPluginAbiStamp;
    const std::string other = GYROCAL_OTHER_ABI_STAMP;
    ASSERT_EQ(mine.size(), 64U);  // a SHA-256 in hex
    ASSERT_EQ(other.size(), 64U);
    ASSERT_NE(mine, other);
    PluginRegistry registry;
    const auto r = registry.load(kFakes / "other_headers" / "gyrocal-fake.so");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    EXPECT_THAT(r.error().message,
                HasSubstr("other_headers/gyrocal-fake.so: plugin built against other interface "
                          "headers: its ABI stamp is " +
                          other + ", this program's is " + mine));
    EXPECT_TRUE(registry.factories().empty());  // refused before any factory is read
    // The same source against this program's headers loads: the headers made the difference.
    EXPECT_TRUE(registry.load(kFakes / "good" / "gyrocal-fake.so").ok());
}

TEST(PluginRegistry, RefusesALibraryWithoutTheEntryPoint) {
    PluginRegistry registry;
    const auto r = registry.load(kFakes / "no_entry" / "gyrocal-fake.so");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.error().message, HasSubstr("not a gyrocal plugin (no gyrocal_plugin_entry)"));
}

TEST(PluginRegistry, RefusesAMissingOrCorruptFile) {
    PluginRegistry registry;
    const auto missing = registry.load(kFakes / "nowhere" / "gyrocal-x.so");
    ASSERT_FALSE(missing.ok());
    EXPECT_THAT(missing.error().message, HasSubstr("cannot load"));
    test::TempDir dir;
    const auto junk = dir.write("gyrocal-junk.so", "this is not an ELF file");
    const auto corrupt = registry.load(junk);
    ASSERT_FALSE(corrupt.ok());
    EXPECT_THAT(corrupt.error().message, HasSubstr("gyrocal-junk.so: cannot load"));
    const auto errors = registry.load_directory(dir.path() / "no-such-dir");
    ASSERT_EQ(errors.size(), 1U);
    EXPECT_THAT(errors[0].message, HasSubstr("no such plugin directory"));
}

TEST(PluginRegistry, RefusesATypeAlreadyKnown) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kFakes / "good" / "gyrocal-fake.so").ok());
    const auto r = registry.load(kFakes / "duplicate" / "gyrocal-fake.so");
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.error().message, HasSubstr("type 'fake-turntable' is already provided by"));
    EXPECT_EQ(registry.factories().size(), 3U);  // only the first plugin's
}

class Create : public ::testing::Test {
  protected:
    void SetUp() override { ASSERT_TRUE(registry_.load(kFakes / "good" / "gyrocal-fake.so").ok()); }
    std::unique_ptr<Device> create(const std::string& type, DeviceKind kind) {
        FactoryArgs args{"turntable", YAML::Load("{type: " + type + "}"), "station.yaml", &host_};
        return registry_.create(type, kind, args, {"station.yaml", 7, 11}, sink_);
    }
    std::string errors() {
        try {
            sink_.throw_if_any();
        } catch (const InputError& e) {
            return e.what();
        }
        return {};
    }
    PluginRegistry registry_;
    HostContext host_;
    DiagnosticSink sink_;
};

TEST_F(Create, MakesADeviceOfTheRightKind) {
    auto d = create("fake-turntable", DeviceKind::turntable);
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->kind(), DeviceKind::turntable);
    EXPECT_EQ(d->name(), "turntable");
    EXPECT_TRUE(sink_.empty());
}

TEST_F(Create, ADeviceLogsToTheHostsLogUnderItsRole) {
    auto lines = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(8);
    host_.log = std::make_shared<spdlog::logger>("bay-2", lines);
    VirtualClock clock;
    host_.clock = &clock;
    auto d = create("fake-turntable", DeviceKind::turntable);
    ASSERT_NE(d, nullptr);
    ASSERT_TRUE(d->connect());
    // The line crossed the plugin boundary into the host's sink, named after the station's
    // log and the device's role.
    const auto logged = lines->last_raw();
    ASSERT_EQ(logged.size(), 1U);
    EXPECT_EQ(std::string(logged[0].logger_name.data(), logged[0].logger_name.size()),
              "bay-2.turntable");
    EXPECT_EQ(logged[0].level, spdlog::level::info);
    EXPECT_EQ(std::string(logged[0].payload.data(), logged[0].payload.size()),
              "connected to nothing");
}

TEST_F(Create, UnknownTypeListsTheKnownOnes) {
    EXPECT_EQ(create("modbus-turntabel", DeviceKind::turntable), nullptr);
    EXPECT_THAT(errors(), HasSubstr("station.yaml:7:11: turntable.driver.type: unknown driver "
                                    "type 'modbus-turntabel' (known turntable types: "
                                    "fake-turntable, fake-turntable-throwing, "
                                    "fake-turntable-silent)"));
}

TEST_F(Create, KindMismatch) {
    EXPECT_EQ(create("fake-turntable", DeviceKind::gyro), nullptr);
    EXPECT_THAT(errors(), HasSubstr("driver type 'fake-turntable' makes a turntable, not a gyro"));
}

TEST_F(Create, AThrowingFactoryIsCaughtInsideThePlugin) {
    EXPECT_EQ(create("fake-turntable-throwing", DeviceKind::turntable), nullptr);
    EXPECT_THAT(errors(), HasSubstr("turntable.driver: cannot open /dev/ttyS9: no such device"));
}

TEST_F(Create, AFactoryFailingSilentlyStillGetsAReason) {
    EXPECT_EQ(create("fake-turntable-silent", DeviceKind::turntable), nullptr);
    EXPECT_THAT(errors(), HasSubstr("the fake-turntable-silent factory failed without a reason"));
}

// The parsed document alone: no file of that name exists, and none is read.
StationDocument document(const std::string& text) {
    const std::string file = "/nonexistent/station.yaml";
    return {file, "/nonexistent", parse_yaml(text, file)};
}

TEST(StationDevices, MissingAndMalformedDriversAreReportedTogether) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kFakes / "good" / "gyrocal-fake.so").ok());
    const StationDocument station = document(
        "turntable:\n  driver: fake-turntable\n"
        "environment:\n  driver: { kind: x }\n");
    VirtualClock clock;
    try {
        (void)load_station_devices(station, registry, clock);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_THAT(what,
                    HasSubstr(":2:11: turntable.driver: expected a mapping with a type: key"));
        EXPECT_THAT(what, HasSubstr("gyro: the station has no gyro: section with a driver:"));
        EXPECT_THAT(what, HasSubstr(":4:11: environment.driver.type: missing"));
    }
}

TEST(StationDevices, AKindMismatchIsLocatedInTheDocument) {
    PluginRegistry registry;
    ASSERT_TRUE(registry.load(kFakes / "good" / "gyrocal-fake.so").ok());
    const StationDocument station = document(
        "turntable:\n  driver: { type: fake-turntable }\n"
        "gyro:\n  driver: { type: fake-turntable }\n");
    VirtualClock clock;
    try {
        (void)load_station_devices(station, registry, clock);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        // Line 4: "  driver: { type: " is 18 characters.
        EXPECT_THAT(e.what(), HasSubstr("/nonexistent/station.yaml:4:19: gyro.driver.type: driver "
                                        "type 'fake-turntable' makes a turntable, not a gyro"));
    }
}

TEST(StationDevices, TheShapeCheckWithoutPluginsNeedsNoDevices) {
    DiagnosticSink sink;
    check_station_drivers(document("turntable: { mpe_arcsec: 0.1 }\n"), sink);
    EXPECT_TRUE(sink.empty());
    check_station_drivers(document("turntable:\n  driver: fake-turntable\n"
                                   "gyro:\n  driver: { counter_bits: 32 }\n"),
                          sink);
    ASSERT_EQ(sink.size(), 2U);
    EXPECT_EQ(sink.diagnostics()[0].describe(),
              "/nonexistent/station.yaml:2:11: turntable.driver: expected a mapping with a type: "
              "key");
    EXPECT_EQ(sink.diagnostics()[1].describe(),
              "/nonexistent/station.yaml:4:11: gyro.driver.type: missing: the driver's type name "
              "(gyrocal drivers lists them)");
}

}  // namespace
}  // namespace gyrocal::drivers
