#pragma once
// Every protocol server of a simulated station, started from its SimConfig: what
// `gyrocal-sim` runs, and what integration tests start in-process on a VirtualClock.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "gyrocal/sim/faults.hpp"
#include "gyrocal/sim/sim_config.hpp"
#include "gyrocal/sim/sim_station.hpp"

namespace gyrocal::sim {

class ModbusServer;
class LineTurntableServer;
class SerialGyroServer;
class CanGyroServer;
class TurntableRegisters;
class EnvironmentRegisters;

// Link faults of each server, settable at run time.
struct SimLinks {
    LinkFaults modbus_tcp;
    LinkFaults modbus_rtu;
    LinkFaults line;
    LinkFaults can;
    LinkFaults serial_gyro;
    LinkFaults env_rtu;
    LinkFaults* find(const std::string& name);  // "modbus_tcp", …; nullptr if unknown
};

struct SimEndpoints {
    std::optional<std::string> modbus_tcp;   // "127.0.0.1:PORT"
    std::optional<std::string> modbus_rtu;   // pty path
    std::optional<std::string> line;         // pty path
    std::optional<std::string> serial_gyro;  // pty path
    std::optional<std::string> env_rtu;      // pty path
    std::optional<std::string> can;          // unix socket path, "socketpair" or "socketcan:IF"
};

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
    std::unique_ptr<ModbusServer> modbus_tcp_;
    std::unique_ptr<ModbusServer> modbus_rtu_;
    std::unique_ptr<ModbusServer> env_rtu_;
    std::unique_ptr<LineTurntableServer> line_;
    std::unique_ptr<SerialGyroServer> serial_gyro_;
    std::unique_ptr<CanGyroServer> can_;
    int can_client_fd_ = -1;
};

}  // namespace gyrocal::sim
