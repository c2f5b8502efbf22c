#pragma once
// Every protocol server of a simulated station, started from its SimConfig: what
// `gyrocal-sim` runs, and what integration tests start in-process on a VirtualClock.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "gyrocal/sim/faults.hpp"
#include "gyrocal/sim/links.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

class ServerThread;
class TurntableRegisters;
class EnvironmentRegisters;

// Link faults of each server (sim/links), settable at run time; find("modbus_tcp") by name.
using SimLinks = PerLink<LinkFaults>;

// Each running server's endpoint, in the form of its link's EndpointKind: tcp "127.0.0.1:PORT",
// pty its path, can a unix socket's path, "socketpair" or "socketcan:IF". Empty: not running.
using SimEndpoints = PerLink<std::optional<std::string>>;

class SimServers {
  public:
    // `runtime_dir` holds the CAN unix socket (when that carrier is chosen). Throws
    // InputError for unreadable protocol files, std::system_error when a server cannot start.
    SimServers(const SimConfig& config, Clock& clock, const std::filesystem::path& runtime_dir);
    SimServers(const SimServers&) = delete;
    SimServers& operator=(const SimServers&) = delete;
    ~SimServers();

    SimStation& station() { return *station_; }
    SimLinks& links() { return links_; }
    const SimEndpoints& endpoints() const { return endpoints_; }
    // The driver's end of the CAN socketpair (carrier socketpair only; owned by the caller
    // once taken, −1 after).
    int take_can_client_fd();
    void stop();

  private:
    std::unique_ptr<SimStation> station_;
    SimLinks links_;
    SimEndpoints endpoints_;
    std::unique_ptr<TurntableRegisters> turntable_tcp_regs_;
    std::unique_ptr<TurntableRegisters> turntable_rtu_regs_;
    std::unique_ptr<EnvironmentRegisters> env_regs_;
    PerLink<std::unique_ptr<ServerThread>> servers_;  // per link of sim/links, or empty
    int can_client_fd_ = -1;
};

}  // namespace gyrocal::sim
