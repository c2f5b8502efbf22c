#pragma once
// A Modbus slave (server) over TCP or RTU, built on libmodbus's server API, exposing one
// device's holding registers as its register map (config/protocols/*.yaml) lays them out.
// Before each read the device refreshes the registers from the physics at clock.now(); after
// each write it acts on what was written. Link faults (LinkFaults) apply per reply.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gyrocal/api/protocol/latch_fifo.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/sim/faults.hpp"
#include "gyrocal/sim/pty.hpp"
#include "gyrocal/sim/server_thread.hpp"
#include "gyrocal/sim/sim_station.hpp"

struct _modbus;
struct _modbus_mapping_t;

namespace gyrocal::sim {

// The register side of a simulated device.
class ModbusDevice {
  public:
    virtual ~ModbusDevice() = default;
    virtual const protocol::RegisterMap& map() const = 0;
    // Registers served, from 0: the map's extent, or more where a device lays out repeated
    // entries from one declared entry (the turntable's latch FIFO).
    virtual int register_count() const { return map().end_address(); }
    // Fills the registers from the device's state, before a read is answered.
    virtual void refresh(std::span<std::uint16_t> registers) = 0;
    // Acts on registers [address, address + count) just written.
    virtual void written(std::span<std::uint16_t> registers, int address, int count) = 0;
};

// The turntable controller: status, position, latches; a command block executed once per new
// cmd_seq (see config/protocols/turntable-modbus.yaml).
class TurntableRegisters final : public ModbusDevice {
  public:
    // Entries of the latch FIFO it serves where the map has one (docs/protocols.md "The latch
    // FIFO"): a window of ten latches at a time.
    static constexpr int kLatchFifoDepth = 10;

    TurntableRegisters(SimStation& station, protocol::RegisterMap map);
    const protocol::RegisterMap& map() const override { return map_; }
    int register_count() const override;
    void refresh(std::span<std::uint16_t> registers) override;
    void written(std::span<std::uint16_t> registers, int address, int count) override;

  private:
    void put(std::span<std::uint16_t> regs, const char* name, double value) const;
    double get(std::span<const std::uint16_t> regs, const char* name) const;

    SimStation& station_;
    protocol::RegisterMap map_;
    std::optional<protocol::LatchFifoLayout> fifo_;
    std::mutex mutex_;            // refresh and written may come from two server threads
    std::uint16_t last_seq_ = 0;  // registers start at 0: the first command uses cmd_seq 1
    std::int16_t last_result_ = 0;
};

// The laboratory's temperature and humidity sensor.
class EnvironmentRegisters final : public ModbusDevice {
  public:
    EnvironmentRegisters(SimStation& station, protocol::RegisterMap map);
    const protocol::RegisterMap& map() const override { return map_; }
    void refresh(std::span<std::uint16_t> registers) override;
    void written(std::span<std::uint16_t>, int, int) override {}

  private:
    SimStation& station_;
    protocol::RegisterMap map_;
};

class ModbusServer final : public ServerThread {
  public:
    // Modbus TCP on bind:port (port 0: ephemeral). Loopback only.
    static std::unique_ptr<ModbusServer> tcp(ModbusDevice& device, LinkFaults& faults,
                                             const std::string& bind, int port);
    // Modbus RTU on a new pseudo-terminal; the driver opens endpoint().
    static std::unique_ptr<ModbusServer> rtu(ModbusDevice& device, LinkFaults& faults, int unit_id);
    ~ModbusServer() override;

    // "127.0.0.1:PORT" for TCP, the pty's slave path for RTU.
    std::string endpoint() const;
    int port() const { return port_; }
    std::uint64_t requests() const { return requests_.load(); }

  private:
    ModbusServer(ModbusDevice& device, LinkFaults& faults);
    bool serve_once() override;
    void serve(int fd);
    bool reply_faulted(int fd, const std::uint8_t* query, int length);
    bool writes_read_only(const std::uint8_t* query) const;
    void apply_write(const std::uint8_t* query);
    // The first register a write (06, 16 or 23) writes.
    int write_address(const std::uint8_t* query) const;
    void close_client(int fd);

    ModbusDevice& device_;
    LinkFaults& faults_;
    _modbus* ctx_ = nullptr;
    _modbus_mapping_t* mapping_ = nullptr;
    bool rtu_ = false;
    int listen_fd_ = -1;
    std::vector<int> clients_;
    std::unique_ptr<Pty> pty_;
    std::string bind_;
    int port_ = 0;
    int unit_id_ = 1;
    std::atomic<std::uint64_t> requests_{0};
};

}  // namespace gyrocal::sim
