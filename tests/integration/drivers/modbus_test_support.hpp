#pragma once
// A simulated turntable controller served over Modbus TCP or RTU, and a modbus-turntable
// driver connected to it, both on one VirtualClock.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/drivers/modbus/modbus_turntable.hpp"
#include "gyrocal/sim/modbus_server.hpp"
#include "quiet_params.hpp"

namespace gyrocal::drivers::modbus::test {

inline const std::string kMaps = std::string{GYROCAL_SOURCE_DIR} + "/config/protocols/";

// Link settings every test starts from: 200 ms timeout, 3 retries, backoff 100 ms → 400 ms.
inline LinkConfig quick_link() {
    LinkConfig link;
    link.response_timeout_ms = 200;
    link.retries = 3;
    link.reconnect_backoff_ms = 100;
    link.reconnect_backoff_max_ms = 400;
    return link;
}

struct SimTable {
    explicit SimTable(bool rtu, std::optional<LatchMode> latch = std::nullopt) {
        server = rtu ? sim::ModbusServer::rtu(regs, faults, 1)
                     : sim::ModbusServer::tcp(regs, faults, "127.0.0.1", 0);
        server->start();
        TurntableConfig config;
        config.link = quick_link();
        if (rtu) {
            config.link.transport = Transport::rtu;
            config.link.device = server->endpoint();
            config.link.baud = 115200;
        } else {
            config.link.port = server->port();
        }
        config.map = protocol::load_register_map(kMaps + "turntable-modbus.yaml");
        config.poll_interval_ms = 10;
        config.command_timeout_ms = 500;
        config.latch = latch;
        table = std::make_unique<ModbusTurntable>("turntable", std::move(config), clock);
    }
    ~SimTable() {
        table->disconnect();
        server->stop();
    }

    VirtualClock clock;
    sim::SimStation station{sim::test::quiet_params(), clock};
    sim::TurntableRegisters regs{station,
                                 protocol::load_register_map(kMaps + "turntable-modbus.yaml")};
    sim::LinkFaults faults;
    std::unique_ptr<sim::ModbusServer> server;
    std::unique_ptr<ModbusTurntable> table;
};

}  // namespace gyrocal::drivers::modbus::test
