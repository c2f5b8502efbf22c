#pragma once
// The simulator's configuration: the `sim:` section of a station file (config/sim.yaml), plus
// the station's `site:`. One file is both the embedded station config and the simulator's
// truth, so the station and its simulator can never disagree about the site.
//
//   site: { latitude_deg: 40 }
//   sim:
//     seed: 1
//     turntable:   { accel_deg_s2: 120, positioning_error_arcsec: 0.08, … }
//     gyro:        { k_nominal: 2768, tilt_deg: 0.1, compensation: { mode: tracking }, … }
//     environment: { temperature_c: 20, … }
//     servers:     { bind: 127.0.0.1, modbus_tcp: { port: 0 }, can: { carrier: socketpair }, … }
//     faults:      { modbus_tcp: { delay_ms: 0 }, … }   (initial link faults)

#include <filesystem>
#include <string>

#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

struct ServerConfig {
    std::string bind = "127.0.0.1";  // Modbus TCP binds here only
    bool modbus_tcp = true;
    int modbus_tcp_port = 0;  // 0: an ephemeral port, printed in the endpoints line
    bool modbus_rtu = true;
    int turntable_unit_id = 1;
    bool line = true;  // the turntable's ASCII line protocol on a pty
    bool can = true;
    std::string can_carrier = "socketpair";  // socketpair | unix | socketcan
    std::string can_interface = "vcan0";     // for socketcan
    bool serial_gyro = true;                 // the DAQ's framed serial protocol on a pty
    bool env_rtu = true;                     // the environment sensor, Modbus RTU on a pty
    int env_unit_id = 2;
    // Protocol description files (absolute, resolved against the config's folder).
    std::filesystem::path turntable_map;
    std::filesystem::path env_map;
    std::filesystem::path gyro_can_layout;
};

struct InitialFaults {
    int modbus_delay_ms = 0;
    int line_garbage_replies = 0;
    int can_lose_frames = 0;
    std::uint32_t counter_before_wrap = 0;  // 0: no wrap injected
};

struct SimConfig {
    std::string source;
    SimParams params;
    ServerConfig servers;
    InitialFaults faults;
};

// Loads and validates; throws InputError with every problem at file:line:column and key
// (unknown keys under `sim:` included). Protocol files default to config/protocols/ beside the
// config file.
SimConfig load_sim_config(const std::filesystem::path& path);

}  // namespace gyrocal::sim
