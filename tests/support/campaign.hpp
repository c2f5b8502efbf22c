#pragma once
// One procedure run by runner::Runner on a VirtualClock against the simulated station, by
// either of two paths with the same SimParams (config/sim.yaml, its seed included):
//
//   in_process  the sim-* devices of config/sim.yaml (sim/devices), driving a SimStation
//               directly, as `gyrocal run` does on the embedded station;
//   protocols   the drivers over their real protocols against the simulator's servers
//               (sim::SimServers) in this process: modbus-turntable over Modbus TCP on
//               127.0.0.1:<ephemeral> with the shipped register map, socketcan-gyro on the CAN
//               socketpair carrier, and host-trigger targeting the gyro (each trigger is a CAN
//               SYNC; the table's PositionLatch reads back over Modbus the latch that the SYNC
//               set in the simulator). No environment sensor: the simulator serves it on Modbus
//               RTU over a pty only, and conditions feed no result.
// and, for the trigger contract (docs/devices.md "Trigger contract"), each of them with the
// simulator decoupled (sim.coupled_trigger: false: the table latches only when told, the gyro only
// on its own trigger, as separate controllers do) and a host-trigger wired by wire_triggers:
//
//   in_process_decoupled  the sim-* devices, host-trigger: the gyro's software trigger, then
//                         the table's latch command;
//   protocols_decoupled   as protocols, but the SYNC latches only the gyro: the table latches
//                         on Modbus command 9, sent by the host trigger after the SYNC.
//
// For the integration test in tests/integration/protocols and the benchmark
// tests/bench/bench_campaign. Header-only; link gyrocal::runner, report, sim_devices,
// drivers_modbus, drivers_can and sim_servers.

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/host_trigger.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/drivers/can/socketcan_gyro.hpp"
#include "gyrocal/drivers/modbus/modbus_turntable.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/report/results_json.hpp"
#include "gyrocal/runner/runner.hpp"
#include "gyrocal/sim/devices/sim_devices.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_servers.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::test {

enum class CampaignPath { in_process, protocols, in_process_decoupled, protocols_decoupled };

inline const char* to_string(CampaignPath p) {
    switch (p) {
        case CampaignPath::in_process:
            return "in-process";
        case CampaignPath::protocols:
            return "protocols";
        case CampaignPath::in_process_decoupled:
            return "in-process, decoupled, host-trigger";
        case CampaignPath::protocols_decoupled:
            return "protocols, decoupled";
    }
    return "?";
}

inline bool decoupled(CampaignPath p) {
    return p == CampaignPath::in_process_decoupled || p == CampaignPath::protocols_decoupled;
}

struct CampaignOutcome {
    std::optional<Error> error;                  // the runner's, if it failed
    std::vector<analysis::RawReading> readings;  // in the order taken
    std::vector<double> reading_station_s;       // station time (since start) of each
    std::vector<analysis::Flag> flags;           // the runner's flags
    double station_s = 0.0;                      // station time of the whole run
    double wall_s = 0.0;                         // real time of the whole run
    double estimate_s = 0.0;                     // engine::estimate_duration of the plan
    nlohmann::ordered_json results;              // the analysis (report::results_json)
};

inline std::filesystem::path source_dir() {
    return GYROCAL_SOURCE_DIR;
}

// The devices over their real protocols. The servers (and the simulator) outlive the devices.
struct ProtocolStation {
    std::unique_ptr<sim::SimServers> servers;
    int can_fd = -1;  // ours; the gyro's carriers are dup()s of it
    drivers::StationDevices devices;

    ProtocolStation() = default;
    ProtocolStation(const ProtocolStation&) = delete;
    ProtocolStation& operator=(const ProtocolStation&) = delete;
    ~ProtocolStation() {
        devices = drivers::StationDevices{};  // the drivers before their servers
        if (can_fd >= 0) {
            ::close(can_fd);
        }
        if (servers) {
            servers->stop();
        }
    }
};

inline std::unique_ptr<ProtocolStation> make_protocol_station(const sim::SimConfig& base,
                                                              Clock& clock) {
    sim::SimConfig config = base;
    config.servers.bind = "127.0.0.1";
    config.servers.modbus_tcp_port = 0;
    config.servers.can_carrier = "socketpair";
    // Only the two links the station uses: no idle server threads on the shared cores.
    config.servers.enabled = sim::per_link(false);
    config.servers.enabled[sim::Link::modbus_tcp] = true;
    config.servers.enabled[sim::Link::can] = true;

    auto s = std::make_unique<ProtocolStation>();
    s->servers =
        std::make_unique<sim::SimServers>(config, clock, std::filesystem::temp_directory_path());
    s->can_fd = s->servers->take_can_client_fd();

    const std::string endpoint = s->servers->endpoints()[sim::Link::modbus_tcp].value();
    drivers::modbus::TurntableConfig table;
    table.link.transport = drivers::modbus::Transport::tcp;
    table.link.host = endpoint.substr(0, endpoint.rfind(':'));
    table.link.port = std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
    table.map =
        protocol::load_register_map(source_dir() / "config/protocols/turntable-modbus.yaml");
    s->devices.turntable =
        std::make_unique<drivers::modbus::ModbusTurntable>("turntable", std::move(table), clock);

    drivers::CanGyroOptions gyro;
    gyro.layout = protocol::load_gyro_can_layout(source_dir() / "config/protocols/gyro-can.yaml");
    auto daq = std::make_unique<drivers::SocketCanGyro>(
        "gyro", clock, gyro, drivers::socketpair_carrier_factory(s->can_fd));
    // A host trigger: the gyro's SYNC, then the table's latch command (wire_triggers).
    s->devices.gyro = std::move(daq);
    s->devices.trigger = std::make_unique<drivers::HostTrigger>("trigger", clock);
    s->devices.host = std::make_unique<drivers::HostContext>();
    s->devices.host->clock = &clock;
    return s;
}

inline drivers::StationDevices make_in_process_devices(const sim::SimConfig& config, Clock& clock,
                                                       bool host_trigger = false) {
    auto station = std::make_shared<sim::SimStation>(config.params, clock);
    drivers::StationDevices d;
    d.host = std::make_unique<drivers::HostContext>();
    d.host->clock = &clock;
    d.turntable = std::make_unique<sim::devices::SimTurntable>("turntable", station);
    // 5 ms: the sim plugin's default poll interval.
    d.gyro = std::make_unique<sim::devices::SimGyroDaq>("gyro", station, Seconds{0.005});
    if (host_trigger) {
        d.trigger = std::make_unique<drivers::HostTrigger>("trigger", clock);
    } else {
        d.trigger = std::make_unique<sim::devices::SimTrigger>("trigger", station);
    }
    d.environment = std::make_unique<sim::devices::SimEnvironment>("environment", station);
    return d;
}

inline engine::Plan compile_or_throw(const std::filesystem::path& procedure,
                                     const engine::StationLimits& limits) {
    engine::CompileResult c = engine::compile_procedure(procedure, limits);
    if (!c.ok()) {
        throw std::runtime_error(procedure.string() + ": " + c.errors.front().describe());
    }
    return std::move(c.plan);
}

// Runs `procedure` on config/sim.yaml's station by `path`, a fresh VirtualClock from 0.
inline CampaignOutcome run_campaign(const std::filesystem::path& procedure, CampaignPath path,
                                    runner::RunnerOptions options = {}) {
    const auto station_file = source_dir() / "config/sim.yaml";
    // The devices are made here, not by the plugins: the station is checked without them.
    const station::Station station = station::load_station(station_file);
    const engine::StationLimits& limits = station.limits;
    const engine::Plan plan = compile_or_throw(procedure, limits);
    sim::SimConfig config = sim::load_sim_config(station_file);
    config.params.coupled_trigger = !decoupled(path);

    VirtualClock clock;
    std::unique_ptr<ProtocolStation> protocols;
    drivers::StationDevices in_process;
    drivers::StationDevices* devices = nullptr;
    if (path == CampaignPath::protocols || path == CampaignPath::protocols_decoupled) {
        protocols = make_protocol_station(config, clock);
        devices = &protocols->devices;
    } else {
        in_process = make_in_process_devices(config, clock, decoupled(path));
        devices = &in_process;
    }

    CampaignOutcome out;
    out.estimate_s = engine::estimate_duration(plan, limits);
    runner::Runner runner(plan, limits, *devices, clock, options);
    runner.on_prompt([](const std::string&) { return true; });
    const auto start = clock.now();
    runner.on_reading([&](const runner::ReadingRecord&) -> Result<void> {
        out.reading_station_s.push_back(seconds_between(start, clock.now()));
        return {};
    });
    const auto wall0 = std::chrono::steady_clock::now();
    const Result<void> r = runner.run();
    out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    out.station_s = seconds_between(start, clock.now());
    if (!r) {
        out.error = r.error();
    }
    out.readings = runner.readings();
    out.flags = runner.flags();
    if (!out.error) {
        analysis::RawDataSet data;
        data.source = procedure.filename().string();
        data.readings = out.readings;
        analysis::AnalysisOptions a;
        a.consistency = plan.consistency == "range" ? metrology::ConsistencyVariant::range
                                                    : metrology::ConsistencyVariant::from_reference;
        out.results = report::results_json(analysis::analyze(data, station.inputs, a));
    }
    return out;
}

}  // namespace gyrocal::test
