#include "gyrocal/sim/sim_servers.hpp"

#include <unistd.h>

#include "gyrocal/api/protocol/gyro_can.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/sim/can_gyro_server.hpp"
#include "gyrocal/sim/line_turntable_server.hpp"
#include "gyrocal/sim/modbus_server.hpp"
#include "gyrocal/sim/serial_gyro_server.hpp"

namespace gyrocal::sim {

LinkFaults* SimLinks::find(const std::string& name) {
    if (name == "modbus_tcp") {
        return &modbus_tcp;
    }
    if (name == "modbus_rtu") {
        return &modbus_rtu;
    }
    if (name == "line") {
        return &line;
    }
    if (name == "can") {
        return &can;
    }
    if (name == "serial_gyro") {
        return &serial_gyro;
    }
    if (name == "env_rtu") {
        return &env_rtu;
    }
    return nullptr;
}

SimServers::SimServers(const SimConfig& config, Clock& clock,
                       const std::filesystem::path& runtime_dir)
    : station_(std::make_unique<SimStation>(config.params, clock)) {
    const ServerConfig& s = config.servers;
    for (const auto& [link, f] : config.faults.links) {
        if (LinkFaults* target = links_.find(link)) {
            target->drop_replies = f.drop_replies;
            target->delay_ms = f.delay_ms;
            target->corrupt_replies = f.corrupt_replies;
            target->exception_replies = f.exception_replies;
            target->garbage_replies = f.garbage_replies;
            target->close_next = f.close_next;
            target->silent = f.silent;
            target->lose_frames = f.lose_frames;
            target->error_frames = f.error_frames;
        }
    }
    if (config.faults.counter_before_wrap > 0) {
        station_->set_counter_near_wrap(config.faults.counter_before_wrap);
    }
    schedule_faults(*station_, config.faults);
    if (config.faults.estop_pressed) {
        station_->press_estop();
    }
    // One register set per transport: each client has its own command sequence numbers.
    if (s.modbus_tcp) {
        turntable_tcp_regs_ = std::make_unique<TurntableRegisters>(
            *station_, protocol::load_register_map(s.turntable_map));
        modbus_tcp_ =
            ModbusServer::tcp(*turntable_tcp_regs_, links_.modbus_tcp, s.bind, s.modbus_tcp_port);
        endpoints_.modbus_tcp = modbus_tcp_->endpoint();
        modbus_tcp_->start();
    }
    if (s.modbus_rtu) {
        turntable_rtu_regs_ = std::make_unique<TurntableRegisters>(
            *station_, protocol::load_register_map(s.turntable_map));
        modbus_rtu_ =
            ModbusServer::rtu(*turntable_rtu_regs_, links_.modbus_rtu, s.turntable_unit_id);
        endpoints_.modbus_rtu = modbus_rtu_->endpoint();
        modbus_rtu_->start();
    }
    if (s.env_rtu) {
        env_regs_ = std::make_unique<EnvironmentRegisters>(*station_,
                                                           protocol::load_register_map(s.env_map));
        env_rtu_ = ModbusServer::rtu(*env_regs_, links_.env_rtu, s.env_unit_id);
        endpoints_.env_rtu = env_rtu_->endpoint();
        env_rtu_->start();
    }
    if (s.line) {
        line_ = std::make_unique<LineTurntableServer>(*station_, links_.line);
        endpoints_.line = line_->endpoint();
        line_->start();
    }
    if (s.serial_gyro) {
        serial_gyro_ = std::make_unique<SerialGyroServer>(*station_, links_.serial_gyro);
        endpoints_.serial_gyro = serial_gyro_->endpoint();
        serial_gyro_->start();
    }
    if (s.can) {
        const protocol::GyroCanLayout layout = protocol::load_gyro_can_layout(s.gyro_can_layout);
        if (s.can_carrier == "socketpair") {
            can_ = CanGyroServer::socketpair(*station_, links_.can, layout, &can_client_fd_);
        } else if (s.can_carrier == "unix") {
            can_ = CanGyroServer::unix_socket(*station_, links_.can, layout,
                                              (runtime_dir / "can0.sock").string());
        } else {
            can_ = CanGyroServer::socketcan(*station_, links_.can, layout, s.can_interface);
        }
        endpoints_.can = can_->endpoint();
        can_->start();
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
    for (ServerThread* t :
         std::initializer_list<ServerThread*>{modbus_tcp_.get(), modbus_rtu_.get(), env_rtu_.get(),
                                              line_.get(), serial_gyro_.get(), can_.get()}) {
        if (t != nullptr) {
            t->stop();
        }
    }
}

}  // namespace gyrocal::sim
