#include "gyrocal/daemon/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::daemon {
namespace {

using ::testing::HasSubstr;

// Every key gyrocald reads, none at its default. Line numbers matter to the tests below.
constexpr const char* kFull = R"(socket: run/gyrocald.sock
socket_group: calibration
database: state/journal.sqlite
plugins: /opt/gyrocal/plugins
stations: ../stations
procedures: procedures/./clause7/..
sim_speed: 1500
watchdog_stall_s: 30
subscriber_queue_kib: 64
log:
  level: debug
  sink: file
  file: log/gyrocald.log
  max_size_mb: 2.5
  max_files: 3
suspenders:
  temperature_low_c: 18.5
  temperature_high_c: 21.5
  temperature_hysteresis_c: 0.3
  max_drift_c_h: 1.5
  drift_hysteresis_c_h: 0.25
  drift_window_s: 900
  humidity_low_pct: 25
  humidity_high_pct: 70
  humidity_hysteresis_pct: 3
  settle_s: 120
  poll_s: 5
)";

// The smallest valid file: the four required keys.
constexpr const char* kMinimal = R"(socket: /run/g.sock
database: /var/lib/g/journal.sqlite
stations: /etc/g/stations
procedures: /usr/share/g/procedures
)";

std::vector<Diagnostic> diagnostics_of(const std::filesystem::path& file) {
    try {
        load_daemon_config(file);
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "expected an InputError for " << file;
    return {};
}

// The one diagnostic naming `field`; fails the test if there is not exactly one.
Diagnostic the_diagnostic(const std::vector<Diagnostic>& ds, const std::string& field) {
    std::vector<Diagnostic> found;
    std::string all;
    for (const auto& d : ds) {
        all += d.describe() + "\n";
        if (d.field == field) {
            found.push_back(d);
        }
    }
    if (found.size() != 1) {
        ADD_FAILURE() << "expected one diagnostic for '" << field << "', got:\n" << all;
        return {};
    }
    return found[0];
}

TEST(DaemonConfig, AFullFileReadsBackEveryKey) {
    test::TempDir dir;
    const auto file = dir.write("gyrocald.yaml", kFull);
    const DaemonConfig c = load_daemon_config(file);
    const auto& d = dir.path();
    EXPECT_EQ(c.source, file.string());
    EXPECT_EQ(c.socket, d / "run/gyrocald.sock");
    ASSERT_TRUE(c.socket_group.has_value());
    EXPECT_EQ(*c.socket_group, "calibration");
    EXPECT_EQ(c.database, d / "state/journal.sqlite");
    EXPECT_EQ(c.tokens_file,
              d / "state/tokens.json");  // docs/console.md "Tokens": beside the journal
    ASSERT_TRUE(c.plugins.has_value());
    EXPECT_EQ(*c.plugins, "/opt/gyrocal/plugins");
    EXPECT_EQ(c.stations, d.parent_path() / "stations");
    EXPECT_EQ(c.procedures, d / "procedures/");
    EXPECT_EQ(c.sim_speed, 1500.0);
    EXPECT_EQ(c.watchdog_stall_s, 30.0);
    EXPECT_EQ(c.subscriber_queue_bytes, 64U * 1024U);
    EXPECT_EQ(c.log.level, "debug");
    EXPECT_EQ(c.log.sink, "file");
    EXPECT_EQ(c.log.file, d / "log/gyrocald.log");
    EXPECT_EQ(c.log.max_size_mb, 2.5);
    EXPECT_EQ(c.log.max_files, 3);
    const auto& s = c.suspenders;
    EXPECT_EQ(s.temperature_low_c, 18.5);
    EXPECT_EQ(s.temperature_high_c, 21.5);
    EXPECT_EQ(s.temperature_hysteresis_c, 0.3);
    EXPECT_EQ(s.max_drift_c_h, 1.5);
    EXPECT_EQ(s.drift_hysteresis_c_h, 0.25);
    EXPECT_EQ(s.drift_window_s, 900.0);
    EXPECT_EQ(s.humidity_low_pct, 25.0);
    EXPECT_EQ(s.humidity_high_pct, 70.0);
    EXPECT_EQ(s.humidity_hysteresis_pct, 3.0);
    EXPECT_EQ(s.settle_s, 120.0);
    EXPECT_EQ(s.poll_s, 5.0);
}

TEST(DaemonConfig, AMinimalFileKeepsTheDefaults) {
    test::TempDir dir;
    const DaemonConfig c = load_daemon_config(dir.write("g.yaml", kMinimal));
    EXPECT_EQ(c.socket, "/run/g.sock");
    EXPECT_EQ(c.database, "/var/lib/g/journal.sqlite");
    EXPECT_EQ(c.tokens_file, "/var/lib/g/tokens.json");
    EXPECT_EQ(c.stations, "/etc/g/stations");
    EXPECT_EQ(c.procedures, "/usr/share/g/procedures");
    EXPECT_FALSE(c.socket_group.has_value());
    EXPECT_FALSE(c.plugins.has_value());
    EXPECT_EQ(c.sim_speed, 0.0);
    EXPECT_EQ(c.watchdog_stall_s, 120.0);
    EXPECT_EQ(c.subscriber_queue_bytes, 1U << 20);
    EXPECT_EQ(c.log.level, "info");
    EXPECT_EQ(c.log.sink, "stderr");
    EXPECT_TRUE(c.log.file.empty());
    // Clause 6.2's figures.
    EXPECT_EQ(c.suspenders.temperature_low_c, 19.0);
    EXPECT_EQ(c.suspenders.temperature_high_c, 21.0);
    EXPECT_EQ(c.suspenders.max_drift_c_h, 1.0);
    EXPECT_EQ(c.suspenders.humidity_low_pct, 30.0);
    EXPECT_EQ(c.suspenders.humidity_high_pct, 75.0);
}

TEST(DaemonConfig, RelativePathsResolveAgainstTheFilesFolderNotTheWorkingDirectory) {
    test::TempDir dir;
    std::filesystem::create_directories(dir.path() / "etc");
    const auto file = dir.write("etc/gyrocald.yaml", R"(socket: gyrocald.sock
database: ../var/journal.sqlite
stations: stations
procedures: ./procedures
plugins: ../lib/plugins
log: { sink: file, file: logs/g.log }
)");
    const DaemonConfig c = load_daemon_config(file);
    const auto etc = dir.path() / "etc";
    EXPECT_EQ(c.socket, etc / "gyrocald.sock");
    EXPECT_EQ(c.database, dir.path() / "var/journal.sqlite");
    EXPECT_EQ(c.stations, etc / "stations");
    EXPECT_EQ(c.procedures, etc / "procedures");
    EXPECT_EQ(*c.plugins, dir.path() / "lib/plugins");
    EXPECT_EQ(c.log.file, etc / "logs/g.log");
    for (const auto& p : {c.socket, c.database, c.stations, c.procedures, *c.plugins, c.log.file}) {
        EXPECT_TRUE(p.is_absolute()) << p;
    }
}

TEST(DaemonConfig, AnUnknownKeyIsNamedWhereItIs) {
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "sim_sped: 10\n"                          // line 5
                                              "log:\n  level: info\n  colour: yes\n");  // line 8
    const auto ds = diagnostics_of(file);
    EXPECT_EQ(the_diagnostic(ds, "sim_sped").describe(),
              file.string() + ":5:1: sim_sped: unknown key");
    EXPECT_EQ(the_diagnostic(ds, "log.colour").describe(),
              file.string() + ":8:3: log.colour: unknown key");
}

TEST(DaemonConfig, EachMissingRequiredKeyIsNamed) {
    for (const std::string key : {"socket", "database", "stations", "procedures"}) {
        test::TempDir dir;
        // kMinimal less the line of `key`; the others are kept so only that one is missing.
        std::string text;
        std::string rest = kMinimal;
        for (std::size_t pos = 0; (pos = rest.find('\n')) != std::string::npos;) {
            const std::string line = rest.substr(0, pos + 1);
            rest.erase(0, pos + 1);
            if (line.rfind(key + ":", 0) != 0) {
                text += line;
            }
        }
        const auto file = dir.write("g.yaml", text);
        const auto ds = diagnostics_of(file);
        ASSERT_EQ(ds.size(), 1U) << key;
        // An absent key has no place of its own: the diagnostic points at the mapping (1:1).
        EXPECT_EQ(ds[0].describe(), file.string() + ":1:1: " + key + ": '" + key + "' is required");
    }
}

TEST(DaemonConfig, AWrongTypeIsNamedAtItsValue) {
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "sim_speed: fast\n"           // line 5, col 12
                                              "watchdog_stall_s: [1, 2]\n"  // line 6, col 19
                                              "log: { max_files: 2.5 }\n"   // line 7, col 19
                                              "suspenders: 3\n");           // line 8, col 13
    const auto ds = diagnostics_of(file);
    const std::string f = file.string();
    EXPECT_EQ(the_diagnostic(ds, "sim_speed").describe(),
              f + ":5:12: sim_speed: expected a number, got 'fast'");
    EXPECT_EQ(the_diagnostic(ds, "watchdog_stall_s").describe(),
              f + ":6:19: watchdog_stall_s: expected a single value");
    EXPECT_EQ(the_diagnostic(ds, "log.max_files").describe(),
              f + ":7:19: log.max_files: expected an integer, got '2.5'");
    EXPECT_EQ(the_diagnostic(ds, "suspenders").describe(),
              f + ":8:13: suspenders: expected a mapping of keys");
}

TEST(DaemonConfig, AFileSinkWithoutAFileIsAnError) {
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "log:\n"            // line 5
                                              "  sink: file\n");  // line 6: the mapping
    const auto d = the_diagnostic(diagnostics_of(file), "log.file");
    EXPECT_EQ(d.where.file, file.string());
    EXPECT_EQ(d.where.line, 6);
    EXPECT_EQ(d.where.column, 3);
    EXPECT_THAT(d.describe(), HasSubstr("log.sink is file but log.file is not given"));
}

TEST(DaemonConfig, AnInvertedTemperatureBandIsAnError) {
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "suspenders:\n"                 // line 5
                                              "  temperature_low_c: 21\n"     // line 6
                                              "  temperature_high_c: 19\n");  // line 7, col 23
    const auto d = the_diagnostic(diagnostics_of(file), "suspenders.temperature_high_c");
    EXPECT_EQ(d.describe(), file.string() +
                                ":7:23: suspenders.temperature_high_c: the temperature band "
                                "must be wider than twice its hysteresis");
}

TEST(DaemonConfig, ABandNarrowerThanTwiceItsHysteresisIsAnError) {
    // 19.8 + 2 × 0.2 = 20.2 ≥ 20.1: no reading could clear a trip.
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "suspenders: { temperature_low_c: 19.8, "
                                              "temperature_high_c: 20.1, humidity_low_pct: 40, "
                                              "humidity_high_pct: 43 }\n");
    const auto ds = diagnostics_of(file);
    EXPECT_EQ(the_diagnostic(ds, "suspenders.temperature_high_c").where.line, 5);
    EXPECT_EQ(the_diagnostic(ds, "suspenders.humidity_high_pct").where.line, 5);
}

TEST(DaemonConfig, ADriftHysteresisAsLargeAsTheLimitIsAnError) {
    // max 0.1 °C/h, hysteresis 0.5: a drift clears at ≤ 0.1 − 0.5 < 0, which never happens.
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "suspenders:\n"                    // line 5
                                              "  max_drift_c_h: 0.1\n"           // line 6
                                              "  drift_hysteresis_c_h: 0.5\n");  // line 7, col 25
    const auto d = the_diagnostic(diagnostics_of(file), "suspenders.drift_hysteresis_c_h");
    EXPECT_EQ(d.describe(), file.string() +
                                ":7:25: suspenders.drift_hysteresis_c_h: the drift hysteresis "
                                "must be below max_drift_c_h, or a drift could never clear");
}

TEST(DaemonConfig, AnUnreadableFileIsNamed) {
    test::TempDir dir;
    const auto file = dir.path() / "absent.yaml";
    const auto ds = diagnostics_of(file);
    ASSERT_EQ(ds.size(), 1U);
    EXPECT_EQ(ds[0].where.file, file.string());
    EXPECT_THAT(ds[0].message, HasSubstr("cannot open"));
}

}  // namespace
}  // namespace gyrocal::daemon

namespace gyrocal::daemon {
namespace {

// docs/console.md "The web console": `http:` read whole, every key; off without it.
TEST(DaemonConfig, TheConsoleIsOffUnlessConfigured) {
    test::TempDir dir;
    const auto c = load_daemon_config(dir.write("g.yaml", kMinimal));
    EXPECT_FALSE(c.http);
}

TEST(DaemonConfig, TheHttpSectionReadsBackEveryKey) {
    test::TempDir dir;
    const auto c = load_daemon_config(dir.write(
        "g.yaml", std::string{kMinimal} + "http:\n"
                                          "  listen: '[::1]:9443'\n"
                                          "  tls: { cert: tls/c.pem, key: /k.pem }\n"
                                          "  tokens: state/tokens.json\n"
                                          "  allow: [127.0.0.0/8, 10.1.2.0/24, 'fd00::/8']\n"
                                          "  max_connections: 10\n"
                                          "  max_connections_per_client: 2\n"
                                          "  max_request_bytes: 4096\n"
                                          "  max_header_fields: 20\n"
                                          "  idle_s: 5\n"
                                          "  max_connections_per_token: 3\n"
                                          "  max_streams: 6\n"
                                          "  max_streams_per_client: 2\n"
                                          "  max_streams_per_token: 1\n"
                                          "  reserved_connections: 0\n"
                                          "  header_s: 2.5\n"));
    ASSERT_TRUE(c.http);
    EXPECT_EQ(c.http->host, "::1");
    EXPECT_EQ(c.http->port, 9443);
    ASSERT_TRUE(c.http->tls);
    EXPECT_EQ(c.http->tls->cert, dir.path() / "tls/c.pem");
    EXPECT_EQ(c.http->tls->key, "/k.pem");
    EXPECT_EQ(c.tokens_file, dir.path() / "state/tokens.json");
    EXPECT_EQ(c.http->allow, (std::vector<std::string>{"127.0.0.0/8", "10.1.2.0/24", "fd00::/8"}));
    EXPECT_EQ(c.http->max_connections, 10U);
    EXPECT_EQ(c.http->max_connections_per_client, 2U);
    EXPECT_EQ(c.http->max_request_bytes, 4096U);
    EXPECT_EQ(c.http->max_header_fields, 20U);
    EXPECT_DOUBLE_EQ(c.http->idle_s, 5.0);
    EXPECT_EQ(c.http->max_connections_per_token, 3U);
    EXPECT_EQ(c.http->max_streams, 6U);
    EXPECT_EQ(c.http->max_streams_per_client, 2U);
    EXPECT_EQ(c.http->max_streams_per_token, 1U);
    EXPECT_EQ(c.http->reserved_connections, 0U);
    EXPECT_DOUBLE_EQ(c.http->header_s, 2.5);
}

// Issue 30 item 11: a socket path bind() cannot take is named by --check, not found at start.
TEST(DaemonConfig, ASocketPathLongerThanSunPathIsNamed) {
    test::TempDir dir;
    const auto with_socket = [](const std::string& path) {
        std::string text = kMinimal;
        const auto at = text.find("socket:");
        text.replace(at, text.find('\n', at) - at, "socket: " + path);
        return text;
    };
    const auto file = dir.write("g.yaml", with_socket("/" + std::string(150, 's')));
    const auto ds = diagnostics_of(file);
    ASSERT_EQ(ds.size(), 1U);
    EXPECT_EQ(ds[0].field, "socket");
    EXPECT_NE(ds[0].message.find("151 bytes long; a Unix socket's path has at most 107"),
              std::string::npos)
        << ds[0].describe();
    // 107 bytes and the NUL: sun_path's 108, the longest that binds.
    EXPECT_NO_THROW(
        (void)load_daemon_config(dir.write("g2.yaml", with_socket("/" + std::string(106, 's')))));
}

TEST(DaemonConfig, HttpErrorsAreNamedWhereTheyAre) {
    test::TempDir dir;
    const auto file = dir.write("g.yaml", std::string{kMinimal} +
                                              "http:\n"                             // line 5
                                              "  listen: localhost\n"               // line 6
                                              "  allow: [10.1.2.3/24, nonsense]\n"  // line 7
                                              "  tls: { cert: c.pem }\n"            // line 8
                                              "  max_header_fields: 2\n"            // line 9
                                              "  colour: blue\n");                  // line 10
    const auto ds = diagnostics_of(file);
    EXPECT_THAT(the_diagnostic(ds, "http.listen").describe(),
                HasSubstr(file.string() + ":6:11: http.listen: 'localhost': expected HOST:PORT"));
    std::string all;
    for (const auto& d : ds) {
        all += d.describe() + "\n";
    }
    // 10.1.2.3/24 has host bits set (the network is 10.1.2.0/24); "nonsense" is no network.
    // Columns: "  allow: [" is 10 characters, so the first item starts at 11, and
    // "10.1.2.3/24, " is 13 more, so the second at 24.
    EXPECT_THAT(all, HasSubstr(":7:11: http.allow: '10.1.2.3/24': its host bits are not zero"));
    EXPECT_THAT(all, HasSubstr(":7:24: http.allow: 'nonsense': expected ADDRESS/PREFIX"));
    EXPECT_THAT(the_diagnostic(ds, "http.tls.key").describe(), HasSubstr(":8:"));
    EXPECT_THAT(the_diagnostic(ds, "http.max_header_fields").describe(), HasSubstr(":9:"));
    EXPECT_EQ(the_diagnostic(ds, "http.colour").describe(),
              file.string() + ":10:3: http.colour: unknown key");
}

}  // namespace
}  // namespace gyrocal::daemon
