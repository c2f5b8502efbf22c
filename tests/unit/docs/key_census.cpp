// Prints the configuration keys the parsers read, one `mapping.key` a line, taken from the
// parsers themselves through the key census (gyrocal/api/key_census.hpp): each parser is run on
// documents that hold every section, and every closed list it checks against reports itself.
// man_keys_test.py compares these lists with the keys the manual pages document (issue 29:
// each key documented once, and a test that the copies agree).
//
//   key_census KIND SOURCE_DIR      KIND: gyrocald.yaml | station | laboratory | procedure |
//                                         archive.yaml
//
// A list item's mapping loses its index ("alerts.webhooks[0]" → "alerts.webhooks"). For the
// procedure language a step's body is named by its step ("steps.move_to"), as the manual's
// STEPS section names it, and the step names are the keys of "steps". The drivers' own
// parameters (`*.driver`) belong to their plugins, not to the station model, and are left out.

#include "gyrocal/api/key_census.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/file_io.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/archive/config.hpp"
#include "gyrocal/daemon/config.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/station/laboratory.hpp"
#include "gyrocal/station/station.hpp"

namespace fs = std::filesystem;
using namespace gyrocal;

namespace {

std::set<std::string> g_keys;
std::string g_kind;

std::string without_indices(const std::string& s) {
    return std::regex_replace(s, std::regex{R"(\[[0-9]+\])"}, "");
}

void record(const std::string& mapping, const std::vector<std::string>& keys) {
    std::string m = without_indices(mapping);
    if (g_kind == "procedure" && !m.empty() && m != "requires" && m != "analysis") {
        // "steps[3]", "steps[3].repeat.run[0]" (an item of a list of steps, whose keys are the
        // step names): "steps". "steps[3].repeat.run[0].sample" (a step's body): its step's
        // name under "steps".
        const auto dot = m.rfind('.');
        m = mapping.ends_with(']') || dot == std::string::npos ? "steps"
                                                               : "steps." + m.substr(dot + 1);
    }
    if (m == "turntable.driver" || m.ends_with(".driver") ||
        m.find(".driver.") != std::string::npos) {
        return;
    }
    for (const auto& k : keys) {
        g_keys.insert(m.empty() ? k : m + "." + k);
    }
}

void write(const fs::path& p, const std::string& text) {
    std::ofstream{p} << text;
}

// Runs a parser; its verdict does not matter here, only which lists it checked.
template <typename F>
void run(F&& parse) {
    try {
        parse();
    } catch (const std::exception&) {
    }
}

// gyrocald.yaml with every section, the optional ones (http with tls, alerts with a webhook and
// a command) included: a parser reads a section's keys only when the section is there.
constexpr const char* kDaemonConfig = R"(socket: run/gyrocald.sock
socket_group: gyrocal
database: state/journal.sqlite
plugins: plugins
station_key: state/station-key.pem
dcc_key: state/dcc-key.pem
stations: stations
procedures: procedures
log: { level: info, sink: file, file: gyrocald.log, max_size_mb: 10, max_files: 5 }
sim_speed: 0
suspenders: { settle_s: 300 }
watchdog_stall_s: 120
preflight_before_start: true
environment_sample_s: 60
subscriber_queue_kib: 1024
clients: { max_connections: 64 }
http:
  listen: 127.0.0.1:0
  tls: { cert: cert.pem, key: key.pem }
  allow: [127.0.0.0/8]
alerts:
  on: [fault]
  webhooks: [ { url: "http://127.0.0.1:9/hook", timeout_s: 5 } ]
  commands: [ { run: [/bin/true], timeout_s: 10 } ]
)";

// A station with every section; sim: with every list and excursion, besides config/sim.yaml.
constexpr const char* kStation = R"(station: { name: census }
site: { latitude_deg: 40 }
turntable: { mpe_arcsec: 0.1, driver: { type: sim-turntable } }
gyro: { tilt_deg: 0.1, driver: { type: sim-gyro } }
trigger: { driver: { type: sim-trigger } }
environment: { driver: { type: sim-environment } }
procedure: { max_read_delay_s: 30 }
sim:
  seed: 1
  gyro:
    compensation: { mode: none }
    noise: { arw_deg_sqrt_h: 0.001, bias_instability_deg_h: 0.001, rrw_deg_h_sqrt_h: 0.001,
             quantization_counts: 1 }
  servers:
    modbus_tcp: { enabled: true }
    modbus_rtu: { enabled: true }
    line: { enabled: true }
    can: { enabled: true }
    serial_gyro: { enabled: true }
    env_rtu: { enabled: true }
  faults:
    modbus_tcp: { drop_replies: 1 }
    modbus_rtu: { drop_replies: 1 }
    line: { drop_replies: 1 }
    can: { lose_frames: 1 }
    serial_gyro: { lose_frames: 1 }
    env_rtu: { drop_replies: 1 }
    temperature_excursion: { delta_c: 1, ramp_s: 1, hold_s: 1 }
    humidity_excursion: { delta_pct: 1, ramp_s: 1, hold_s: 1 }
    link_loss: [ { device: gyro, start_s: 1, duration_s: 1 } ]
    gyro_status: [ { status: warmup, start_s: 0, duration_s: 1 } ]
)";

// Every step once, and every optional key of a procedure's header.
constexpr const char* kProcedure = R"(procedure: census
spec_clause: "7.4"
title: every step
requires: { axis: up, motorised_pointing: false }
parameters: { rate: 60 deg/s }
steps:
  - prompt: mount it
  - check_environment: { temperature: 20 ± 1 degC }
  - earth_rate_compensation: {}
  - set_pointing: up
  - zero: [turntable, gyro]
  - move_to: { angle: 10 deg, rate: $rate }
  - move_by: { angle: 10 deg, rate: $rate, max_time: 10 s }
  - settle: 1 s
  - dwell: 1 s
  - sample: { item: E, point: 10 deg, average: 1 s, max_delay: 30 s }
  - run: [ { settle: 1 s } ]
  - run: [ { static_record: { duration: 1 s, rate_hz: 10 } } ]
  - repeat: { count: 2, var: i, run: [ { settle: 1 s } ] }
  - for_each: { var: a, values: [10 deg], steps: [ { settle: 1 s } ] }
  - include: { file: included.yaml, parameters: { x: 1 } }
analysis: { items: [E], consistency: from-reference }
)";

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: key_census gyrocald.yaml|station|laboratory|procedure|archive.yaml "
                     "SOURCE_DIR\n";
        return 2;
    }
    g_kind = argv[1];
    const fs::path source = argv[2];
    const fs::path dir = fs::temp_directory_path() / ("gyrocal-key-census-" + g_kind);
    fs::create_directories(dir);
    set_key_census(record);

    if (g_kind == "gyrocald.yaml") {
        write(dir / "gyrocald.yaml", kDaemonConfig);
        run([&] { daemon::load_daemon_config(dir / "gyrocald.yaml"); });
    } else if (g_kind == "station") {
        for (const fs::path& file :
             {source / "config/sim.yaml", source / "config/lab-example.yaml"}) {
            run([&] { station::load_station(file, nullptr); });
            run([&] { sim::load_sim_config(file); });
        }
        write(dir / "station.yaml", kStation);
        run([&] { station::load_station(dir / "station.yaml", nullptr); });
        run([&] { sim::load_sim_config(dir / "station.yaml"); });
    } else if (g_kind == "laboratory") {
        run([&] { station::load_laboratory(source / "config/laboratory.yaml"); });
        // The keys the example leaves out: an interval agreed with the customers, and each
        // standard's own chain (the example states neither).
        write(dir / "laboratory.yaml",
              "laboratory:\n  name: n\n  certificate_number: \"N-{serial}\"\n"
              "  traceability: t\n  recalibration_interval_months: 12\n"
              "traceability: { turntable: a, trigger: b, environment: c }\n"
              "signatories: [ { name: s, function: f } ]\n");
        run([&] { station::load_laboratory(dir / "laboratory.yaml"); });
    } else if (g_kind == "procedure") {
        write(dir / "included.yaml",
              "procedure: inc\nspec_clause: \"7.4\"\nsteps: [ { settle: 1 s } ]\n");
        write(dir / "census.yaml", kProcedure);
        const engine::StationLimits limits;
        run([&] { engine::compile_procedure(dir / "census.yaml", limits); });
        for (const auto& e : fs::directory_iterator(source / "procedures/clause7")) {
            run([&] { engine::compile_procedure(e.path(), limits); });
        }
    } else if (g_kind == "archive.yaml") {
        // gyrocal-archive's configuration (issue 26), every key and a journal's.
        write(dir / "archive.yaml",
              "database: service=gyrocal\npoll_ms: 500\njournals: [ { path: j.sqlite, station: "
              "s } ]\n");
        run([&] { archive::load_archive_config(dir / "archive.yaml"); });
    } else {
        std::cerr << "key_census: unknown kind " << g_kind << "\n";
        return 2;
    }
    set_key_census({});
    fs::remove_all(dir);
    for (const auto& k : g_keys) {
        std::cout << k << "\n";
    }
    return g_keys.empty() ? 1 : 0;
}
