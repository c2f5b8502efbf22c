#pragma once
// The simulator's configuration: the `sim:` section of a station file (config/sim.yaml), plus
// the station's `site:`. One file is both the embedded station config and the simulator's
// truth, so the station and its simulator can never disagree about the site.
//
// The one parser of that section, for both of its readers: gyrocal-sim and its protocol
// servers (sim/servers), and the in-process sim plugin (sim/devices). It is a library of its
// own (gyrocal::sim_config) so that the plugin takes it without the servers and libmodbus;
// `servers:` is parsed here too, as plain data, so an unknown key under sim: is an error for
// both readers alike.
//
//   site: { latitude_deg: 40 }
//   sim:
//     seed: 1
//     run_scoped: false   # true: every run powers the table and gyro up afresh (begin_run)
//     turntable:   { accel_deg_s2: 120, positioning_error_arcsec: 0.08, … }
//     gyro:        { k_nominal: 2768, tilt_deg: 0.1, compensation: { mode: tracking }, … }
//     environment: { temperature_c: 20, … }
//     servers:     { bind: 127.0.0.1, modbus_tcp: { port: 0 }, can: { carrier: socketpair }, … }
//     faults:      { modbus_tcp: { delay_ms: 50 }, temperature_excursion: { delta_c: 2 }, … }
//       link_loss: [ { device: gyro, start_s: 50, duration_s: 10 } ]   # in-process devices

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/sim/links.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

struct ServerConfig {
    std::string bind = "127.0.0.1";  // Modbus TCP binds here only
    // sim.servers.<link>.enabled, per link of sim/links (every link is on by default).
    PerLink<bool> enabled = per_link(true);
    int modbus_tcp_port = 0;  // 0: an ephemeral port, printed in the endpoints line
    int turntable_unit_id = 1;
    std::string can_carrier = "socketpair";  // socketpair | unix | socketcan
    std::string can_interface = "vcan0";     // for socketcan
    int env_unit_id = 2;
    // Protocol description files (absolute, resolved against the config's folder).
    std::filesystem::path turntable_map;
    std::filesystem::path env_map;
    std::filesystem::path gyro_can_layout;
};

// Faults present from the start (`sim.faults`), for runs that must meet them without a test
// reaching into the process: per link (sim/links) the LinkFaults counters, plus physical ones.
struct LinkFaultSettings {
    int drop_replies = 0;
    int delay_ms = 0;
    int corrupt_replies = 0;
    int exception_replies = 0;
    int garbage_replies = 0;
    int close_next = 0;
    bool silent = false;
    int lose_frames = 0;
    int error_frames = 0;
};

struct ExcursionSettings {
    double start_s = 0.0;  // station time the ramp starts
    double delta = 0.0;
    double ramp_s = 60.0;
    double hold_s = 600.0;
};

struct InitialFaults {
    PerLink<std::optional<LinkFaultSettings>> links;  // a link without sim.faults.<link>: none
    std::uint32_t counter_before_wrap = 0;            // 0: no wrap injected
    std::optional<ExcursionSettings> temperature_excursion;  // delta in °C
    std::optional<ExcursionSettings> humidity_excursion;     // delta in %RH
    bool estop_pressed = false;
    std::vector<LinkLossWindow> link_loss;  // honoured by the in-process sim devices
    std::vector<GyroStatusWindow> gyro_status;
};

// Puts the faults that are scheduled in station time (the excursions, the link losses) into
// a station: the in-process sim plugin and SimServers both call it at start-up.
void schedule_faults(SimStation& station, const InitialFaults& faults);

struct SimConfig {
    std::string source;
    std::string sha256;  // of the file's bytes as load_sim_config read them; empty otherwise
    SimParams params;
    ServerConfig servers;
    InitialFaults faults;
};

// Loads and validates; throws InputError with every problem at file:line:column and key
// (unknown keys under `sim:` included). Protocol files default to config/protocols/ beside the
// config file.
SimConfig load_sim_config(const std::filesystem::path& path);
// The same from a station document already parsed (`file` names it in diagnostics; protocol
// files resolve against `config_dir`): the in-process sim plugin reads the station the host
// parsed, not the file again.
SimConfig parse_sim_config(const YAML::Node& root, const std::string& file,
                           const std::filesystem::path& config_dir);

}  // namespace gyrocal::sim
