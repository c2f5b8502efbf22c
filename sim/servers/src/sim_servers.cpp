#include "gyrocal/sim/sim_servers.hpp"

#include <unistd.h>

#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "gyrocal/sim/modbus_server.hpp"
#include "gyrocal/sim/serial_gyro_server.hpp"
#include "gyrocal/sim/server_thread.hpp"

namespace gyrocal::sim {

SimServers::SimServers(const SimConfig& config, Clock& clock,
                       const std::filesystem::path& runtime_dir)
    : station_(std::make_unique<SimStation>(config.params, clock)) {
    const ServerConfig& s = config.servers;
    for (const LinkInfo& link : kLinks) {
        if (const auto& f = config.faults.links[link.link]) {
            LinkFaults& target = links_[link.link];
            target.drop_replies = f->drop_replies;
            target.delay_ms = f->delay_ms;
            target.corrupt_replies = f->corrupt_replies;
            target.exception_replies = f->exception_replies;
            target.garbage_replies = f->garbage_replies;
            target.close_next = f->close_next;
            target.silent = f->silent;
            target.lose_frames = f->lose_frames;
            target.error_frames = f->error_frames;
        }
    }
    if (config.faults.counter_before_wrap > 0) {
        station_->set_counter_near_wrap(config.faults.counter_before_wrap);
    }
    schedule_faults(*station_, config.faults);
    if (config.faults.estop_pressed) {
        station_->press_estop();
    }
    // Each enabled link's server, by the table's server kind. One register set per transport:
    // each client has its own command sequence numbers.
    for (const LinkInfo& link : kLinks) {
        if (!s.enabled[link.link]) {
            continue;
        }
        LinkFaults& faults = links_[link.link];
        std::string endpoint;
        switch (link.server) {
            case ServerKind::modbus_tcp: {
                turntable_tcp_regs_ = std::make_unique<TurntableRegisters>(
                    *station_, protocol::load_register_map(s.turntable_map));
                auto server =
                    ModbusServer::tcp(*turntable_tcp_regs_, faults, s.bind, s.modbus_tcp_port);
                endpoint = server->endpoint();
                servers_[link.link] = std::move(server);
                break;
            }
            case ServerKind::modbus_rtu: {
                // Two links speak Modbus RTU: the turntable's and the environment sensor's.
                std::unique_ptr<ModbusServer> server;
                if (link.device == "environment") {
                    env_regs_ = std::make_unique<EnvironmentRegisters>(
                        *station_, protocol::load_register_map(s.env_map));
                    server = ModbusServer::rtu(*env_regs_, faults, s.env_unit_id);
                } else {
                    turntable_rtu_regs_ = std::make_unique<TurntableRegisters>(
                        *station_, protocol::load_register_map(s.turntable_map));
                    server = ModbusServer::rtu(*turntable_rtu_regs_, faults, s.turntable_unit_id);
                }
                endpoint = server->endpoint();
                servers_[link.link] = std::move(server);
                break;
            }
            case ServerKind::line_turntable: {
                auto server = std::make_unique<LineTurntableServer>(*station_, faults);
                endpoint = server->endpoint();
                servers_[link.link] = std::move(server);
                break;
            }
            case ServerKind::serial_gyro: {
                auto server = std::make_unique<SerialGyroServer>(*station_, faults);
                endpoint = server->endpoint();
                servers_[link.link] = std::move(server);
                break;
            }
            case ServerKind::can_gyro: {
                const protocol::GyroCanLayout layout =
                    protocol::load_gyro_can_layout(s.gyro_can_layout);
                std::unique_ptr<CanGyroServer> server;
                if (s.can_carrier == "socketpair") {
                    server = CanGyroServer::socketpair(*station_, faults, layout, &can_client_fd_);
                } else if (s.can_carrier == "unix") {
                    server = CanGyroServer::unix_socket(*station_, faults, layout,
                                                        (runtime_dir / "can0.sock").string());
                } else {
                    server = CanGyroServer::socketcan(*station_, faults, layout, s.can_interface);
                }
                endpoint = server->endpoint();
                servers_[link.link] = std::move(server);
                break;
            }
        }
        endpoints_[link.link] = endpoint;
        servers_[link.link]->start();
    }
}

SimServers::~SimServers() {
    stop();
    if (can_client_fd_ >= 0) {
        ::close(can_client_fd_);
    }
}

int SimServers::take_can_client_fd() {
    const int fd = can_client_fd_;
    can_client_fd_ = -1;
    return fd;
}

void SimServers::stop() {
    for (const auto& server : servers_.values) {
        if (server != nullptr) {
            server->stop();
        }
    }
}

}  // namespace gyrocal::sim
