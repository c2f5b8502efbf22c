// The station model: a station file's text parsed once and checked whole. Every line and
// column below is counted by hand from the text in the test (lines and columns from 1).

#include "gyrocal/station/station.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::station {
namespace {

using ::testing::HasSubstr;

// A simulated station, one key per line so a test can replace a line by its number.
const std::vector<std::string> kLines = {
    "station: { name: bay 2 }",                                             // 1
    "site:",                                                                // 2
    "  latitude_deg: 40.0",                                                 // 3
    "turntable:",                                                           // 4
    "  mpe_arcsec: 0.10",                                                   // 5
    "  model: T-1",                                                         // 6
    "  driver: { type: sim-turntable }",                                    // 7
    "gyro:",                                                                // 8
    "  tilt_deg: 0.1",                                                      // 9
    "  drift_deg_h: 0.005",                                                 // 10
    "  driver: { type: sim-gyro }",                                         // 11
    "procedure:",                                                           // 12
    "  max_read_delay_s: 30",                                               // 13
    "sim:",                                                                 // 14
    "  seed: 7",                                                            // 15
    "  turntable: { max_rate_deg_s: 200 }  # the simulated table's limit",  // 16
};

// kLines with line `n` (1-based) replaced by `text` (which may hold several lines).
std::string station_with(std::size_t n = 0, const std::string& text = "") {
    std::string out;
    for (std::size_t i = 0; i < kLines.size(); ++i) {
        out += (i + 1 == n ? text : kLines[i]) + "\n";
    }
    return out;
}

const drivers::PluginRegistry& plugins() {
    static const drivers::PluginRegistry* registry = [] {
        auto* r = new drivers::PluginRegistry;
        const auto loaded =
            r->load(std::filesystem::path{GYROCAL_PLUGIN_BUILD_DIR} / "gyrocal-sim.so");
        if (!loaded) {
            ADD_FAILURE() << loaded.error().message;
        }
        return r;
    }();
    return *registry;
}

// The file name is never opened: parse_station works on the text alone.
const std::string kFile = "/nonexistent/stations/bay2.yaml";

std::string error_of(const std::string& text, bool with_plugins = true) {
    try {
        (void)parse_station(text, kFile, with_plugins ? &plugins() : nullptr);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected InputError for\n" << text;
    return {};
}

TEST(Station, OneValueWithEveryConsumersPart) {
    const std::string text = station_with();
    const Station s = parse_station(text, kFile, &plugins());
    EXPECT_EQ(s.file, kFile);
    EXPECT_EQ(s.config_dir, "/nonexistent/stations");
    EXPECT_EQ(s.text, text);
    EXPECT_EQ(s.name, "bay 2");
    EXPECT_EQ(s.turntable.model, "T-1");
    EXPECT_TRUE(s.simulated);
    // The engine's limits: sim.turntable's rate wins; the rest are StationLimits' defaults.
    EXPECT_EQ(s.limits.max_rate_deg_s, 200.0);
    EXPECT_EQ(s.limits.accel_deg_s2, 120.0);
    // The analysis inputs, each from the station.
    EXPECT_EQ(s.inputs.table_mpe_arcsec, 0.10);
    EXPECT_EQ(s.inputs.tilt_deg, 0.1);
    EXPECT_EQ(s.inputs.drift_deg_h, 0.005);
    EXPECT_EQ(s.inputs.max_read_delay_s, 30.0);
    ASSERT_TRUE(s.inputs.latitude_deg.has_value());
    EXPECT_EQ(*s.inputs.latitude_deg, 40.0);
    EXPECT_EQ(s.inputs.source, kFile);
}

TEST(Station, TheScaleFactorAndTheCounterWidthReachTheAnalysis) {
    // Issue 23.6: gyro.counts_per_deg and its tolerance are the analysis's (and the runner's)
    // nominal; the counter width is the gyro driver's counter_bits, else the simulator's.
    const Station s = parse_station(
        station_with(11,
                     "  counts_per_deg: 2768\n  counts_per_deg_tolerance_percent: 5\n"
                     "  driver: { type: sim-gyro }\n"
                     "  # the DAQ's width below, as sim.gyro states it"),
        kFile, nullptr);
    ASSERT_TRUE(s.inputs.counts_per_deg && s.limits.gyro_counts_per_deg);
    EXPECT_EQ(*s.inputs.counts_per_deg, 2768.0);
    EXPECT_EQ(*s.limits.gyro_counts_per_deg, 2768.0);
    EXPECT_EQ(s.inputs.counts_per_deg_tolerance_percent, 5.0);
    EXPECT_FALSE(s.inputs.counter_bits);  // neither the driver nor sim.gyro says
    const Station sim16 =
        parse_station(station_with() + "  gyro: { counter_bits: 16 }\n", kFile, nullptr);
    EXPECT_EQ(sim16.inputs.counter_bits, 16);
    // A driver that declares its width wins: the case of a 16-bit DAQ declared as 32-bit.
    const Station declared = parse_station(
        station_with(11, "  driver: { type: sim-gyro, counter_bits: 32 }") +
            "  gyro: { counter_bits: 16 }\n",
        kFile, nullptr);
    EXPECT_EQ(declared.inputs.counter_bits, 32);
}

TEST(Station, TheHashIsTheTextsSha256) {
    // The smallest station, "{}" (two bytes, 0x7b 0x7d); its SHA-256 by coreutils,
    // `printf '{}' | sha256sum`.
    const Station s = parse_station("{}", "empty.yaml");
    EXPECT_EQ(s.sha256, "44136fa355b3678a1146ad16f7e8649e94fb4fc21fe77e8310c060f61caaff8a");
    EXPECT_EQ(s.text, "{}");
    EXPECT_FALSE(s.simulated);
}

TEST(Station, ANumberThatIsNotANumber) {
    // Line 5, "  mpe_arcsec: " is 14 characters: the value starts at column 15.
    EXPECT_THAT(error_of(station_with(5, "  mpe_arcsec: abc")),
                HasSubstr(kFile + ":5:15: turntable.mpe_arcsec: expected a number, got 'abc'"));
}

TEST(Station, ANegativeMpe) {
    EXPECT_THAT(error_of(station_with(5, "  mpe_arcsec: -1")),
                HasSubstr(kFile + ":5:15: turntable.mpe_arcsec: value -1 out of range"));
    // 0 is in the reader's range but not in (0, 3600].
    EXPECT_THAT(error_of(station_with(5, "  mpe_arcsec: 0")),
                HasSubstr(kFile + ":5:15: turntable.mpe_arcsec: must be greater than 0"));
}

TEST(Station, ATiltOfNinetyDegrees) {
    // Line 9, "  tilt_deg: " is 12 characters: column 13. The range is [0, 90).
    EXPECT_THAT(error_of(station_with(9, "  tilt_deg: 90")),
                HasSubstr(kFile + ":9:13: gyro.tilt_deg: value 90 out of range"));
}

TEST(Station, AMisspeltKey) {
    EXPECT_THAT(error_of(station_with(5, "  mpe_arcsecs: 0.10")),
                HasSubstr(kFile + ":5:3: turntable.mpe_arcsecs: unknown key"));
    EXPECT_THAT(error_of(station_with(12, "procedur:")),
                HasSubstr(kFile + ":12:1: procedur: unknown key"));
}

TEST(Station, ADuplicateKeyInASection) {
    // A second tilt_deg on line 10: yaml-cpp would answer 0.1 and drop 0.3 in silence.
    EXPECT_THAT(error_of(station_with(9, "  tilt_deg: 0.1\n  tilt_deg: 0.3")),
                HasSubstr(kFile + ":10:3: gyro.tilt_deg: duplicate key"));
    // A second turntable: section on line 8.
    EXPECT_THAT(error_of(station_with(8, "turntable: { mpe_arcsec: 0.5 }\ngyro:")),
                HasSubstr(kFile + ":8:1: turntable: duplicate key"));
}

TEST(Station, ADuplicateKeyWhereNoStationReaderLooks) {
    // In a driver: mapping, line 7: "  driver: { " is 12 characters and "type: sim-turntable, "
    // 21, so the second type starts at column 34. Found with or without the plugins, once.
    const std::string text = station_with(7, "  driver: { type: sim-turntable, type: sim-gyro }");
    for (const bool with_plugins : {false, true}) {
        const std::string e = error_of(text, with_plugins);
        const std::string expected = kFile + ":7:34: turntable.driver.type: duplicate key";
        EXPECT_THAT(e, HasSubstr(expected)) << with_plugins;
        EXPECT_EQ(e.find(expected), e.rfind(expected)) << "reported twice:\n" << e;
    }
    // In the sim: section, line 16 (a second seed).
    EXPECT_THAT(error_of(station_with(16, "  seed: 8"), false),
                HasSubstr(kFile + ":16:3: sim.seed: duplicate key"));
}

TEST(Station, ABadDriverParameterIsRefusedByItsFactory) {
    // Line 11: "  driver: { type: sim-gyro, " is 28 characters, "poll_interval_ms: " 18: the
    // value starts at column 47. The sim-gyro factory allows [0.1, 10000] ms.
    EXPECT_THAT(error_of(station_with(11, "  driver: { type: sim-gyro, poll_interval_ms: 0 }")),
                HasSubstr(kFile + ":11:47: gyro.driver.poll_interval_ms: value 0 out of range "
                                  "[0.1, 10000]"));
    // A parameter the driver does not have: column 13 ("  driver: { " is 12 characters).
    EXPECT_THAT(error_of(station_with(7, "  driver: { port: 502, type: sim-turntable }")),
                HasSubstr(kFile + ":7:13: turntable.driver.port: unknown key"));
    // An unknown type: "  driver: { type: " is 18 characters.
    EXPECT_THAT(error_of(station_with(7, "  driver: { type: sim-turntabel }")),
                HasSubstr(kFile + ":7:19: turntable.driver.type: unknown driver type "
                                  "'sim-turntabel'"));
    // The sim plugin checks the sim: section from the text given, not from a file.
    EXPECT_THAT(error_of(station_with(15, "  seeed: 7")),
                HasSubstr(kFile + ":15:3: sim.seeed: unknown key"));
}

TEST(Station, WithoutThePluginsTheDriversAreCheckedForShapeOnly) {
    // `gyrocal analyze` needs no drivers: a bad parameter is not its business...
    EXPECT_NO_THROW((void)parse_station(
        station_with(11, "  driver: { type: sim-gyro, poll_interval_ms: 0 }"), kFile));
    // ...a driver: without a type still is (line 11, the mapping starts at column 11).
    EXPECT_THAT(error_of(station_with(11, "  driver: { poll_interval_ms: 5 }"), false),
                HasSubstr(kFile + ":11:11: gyro.driver.type: missing"));
    // A station of Type B inputs alone (tests/data/example-station.yaml) has no devices.
    EXPECT_NO_THROW((void)parse_station("turntable: { mpe_arcsec: 0.2 }\n", kFile));
}

TEST(Station, WithThePluginsATableAndAGyroAreRequired) {
    EXPECT_THAT(error_of("turntable: { mpe_arcsec: 0.2 }\n"),
                HasSubstr("gyro: the station has no gyro: section with a driver:"));
}

TEST(Station, EveryProblemIsReportedInFileOrder) {
    std::vector<std::string> lines = kLines;
    lines[4] = "  mpe_arcsec: abc";                            // 5:15
    lines[6] = "  driver: { type: sim-turntable, speed: 3 }";  // 7:34
    lines[8] = "  tilt_deg: 90";                               // 9:13
    lines[12] = "  max_read_delay: 30";                        // 13:3
    std::string text;
    for (const auto& l : lines) {
        text += l + "\n";
    }
    const std::string e = error_of(text);
    const std::vector<std::string> expected = {
        kFile + ":5:15: turntable.mpe_arcsec: expected a number",
        kFile + ":7:34: turntable.driver.speed: unknown key",
        kFile + ":9:13: gyro.tilt_deg: value 90 out of range",
        kFile + ":13:3: procedure.max_read_delay: unknown key",
    };
    std::size_t at = 0;
    for (const auto& x : expected) {
        const std::size_t found = e.find(x);
        ASSERT_NE(found, std::string::npos) << x << "\nnot in\n" << e;
        EXPECT_GE(found, at) << x << " out of order in\n" << e;
        at = found;
    }
    // Four problems, four lines.
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 3) << e;
}

TEST(Station, ASyntaxErrorAndANonMapping) {
    EXPECT_THAT(error_of("gyro:\n  tilt_deg: [0.1\n"), HasSubstr(kFile + ":"));
    EXPECT_THAT(error_of("gyro:\n  tilt_deg: [0.1\n"), HasSubstr("YAML syntax"));
    EXPECT_THAT(error_of("- a\n- b\n"), HasSubstr("a station file is a YAML mapping"));
    // An empty file is an empty document, not a station.
    EXPECT_THAT(error_of(""), HasSubstr("a station file is a YAML mapping"));
    EXPECT_THAT(error_of("gyro: 5\n", false), HasSubstr(kFile + ":1:7: gyro: expected a mapping"));
}

TEST(Station, LoadReadsTheFileOnceAndRefusesWhatIsNotAFile) {
    test::TempDir dir;
    const std::string text = station_with();
    const auto p = dir.write("bay2.yaml", text);
    const Station s = load_station(p, &plugins());
    EXPECT_EQ(s.text, text);
    EXPECT_EQ(s.file, p.string());
    EXPECT_EQ(s.config_dir, dir.path());
    const auto refused = [](const std::filesystem::path& path) {
        try {
            (void)load_station(path);
        } catch (const InputError& e) {
            return std::string{e.what()};
        }
        return std::string{"no error"};
    };
    // A directory is an error naming it, never an empty station text.
    EXPECT_THAT(refused(dir.path()),
                HasSubstr(dir.path().string() + ": not a regular file (a directory)"));
    EXPECT_THAT(refused(dir.path() / "missing.yaml"),
                HasSubstr((dir.path() / "missing.yaml").string() + ": cannot open:"));
}

TEST(Station, TheDevicesComeFromTheParsedTextNotTheFile) {
    // The file named does not exist; the sim devices are made from the text's sim: section.
    const Station s = parse_station(station_with(), kFile, &plugins());
    VirtualClock clock;
    const drivers::StationDevices d = make_devices(s, plugins(), clock);
    ASSERT_NE(d.turntable, nullptr);
    ASSERT_NE(d.gyro, nullptr);
    // No trigger: in the file: the host's, which reaches the DAQ by its software trigger.
    ASSERT_NE(d.trigger, nullptr);
    EXPECT_FALSE(d.trigger->reaches_daq());
    EXPECT_EQ(d.environment, nullptr);
}

}  // namespace
}  // namespace gyrocal::station
