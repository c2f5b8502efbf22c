#include "recording.hpp"

#include <stdexcept>

namespace gyrocal::sim {

namespace {

int port_of(const std::string& endpoint) {
    return std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
}

}  // namespace

RecordingServers::RecordingServers(const SimConfig& config, Clock& clock,
                                   const std::filesystem::path& runtime_dir,
                                   const std::filesystem::path& dir,
                                   const RecordingProvenance& provenance) {
    const ServerConfig& s = config.servers;
    // The servers move out of the way: an ephemeral port, a socket one folder down.
    SimConfig inner = config;
    inner.servers.modbus_tcp_port = 0;
    const std::filesystem::path server_dir = runtime_dir / "server";
    std::filesystem::create_directories(server_dir);
    std::filesystem::create_directories(dir);
    servers_ = std::make_unique<SimServers>(inner, clock, server_dir);
    endpoints_ = servers_->endpoints();

    const auto header = [&](const std::string& link, const std::string& endpoint) {
        CaptureHeader h;
        capture_link(link, &h.device, &h.protocol);
        h.link = link;
        h.endpoint = endpoint;
        h.date = provenance.date;
        h.config = provenance.config;
        h.config_sha256 = provenance.config_sha256;
        h.gyrocal = GYROCAL_RELEASE;
        h.clock = provenance.clock;
        return h;
    };
    if (endpoints_.modbus_tcp) {
        auto writer = std::make_unique<CaptureWriter>(
            dir, header("modbus_tcp", "tcp " + s.bind + ":" + std::to_string(s.modbus_tcp_port)));
        captures_.push_back(writer->path());
        auto tap = WireTap::tcp(s.bind, s.modbus_tcp_port, "127.0.0.1",
                                port_of(*endpoints_.modbus_tcp), std::move(writer), clock);
        endpoints_.modbus_tcp = tap->endpoint();
        taps_.push_back(std::move(tap));
    }
    if (endpoints_.can && s.can_carrier == "unix") {
        auto writer = std::make_unique<CaptureWriter>(dir, header("can", "unix"));
        captures_.push_back(writer->path());
        auto tap = WireTap::unix_socket((runtime_dir / "can0.sock").string(), *endpoints_.can,
                                        std::move(writer), clock);
        endpoints_.can = tap->endpoint();
        taps_.push_back(std::move(tap));
    } else if (endpoints_.can) {
        not_recorded_.push_back("can (carrier " + s.can_carrier + "; only unix is recorded)");
    }
    for (const auto& [name, endpoint] :
         {std::pair{"modbus_rtu", endpoints_.modbus_rtu}, std::pair{"line", endpoints_.line},
          std::pair{"serial_gyro", endpoints_.serial_gyro},
          std::pair{"env_rtu", endpoints_.env_rtu}}) {
        if (endpoint) {
            not_recorded_.push_back(std::string{name} + " (a pty)");
        }
    }
    for (const auto& t : taps_) {
        t->start();
    }
}

RecordingServers::~RecordingServers() {
    stop();
}

void RecordingServers::stop() {
    for (const auto& t : taps_) {
        t->finish();
    }
    if (servers_) {
        servers_->stop();
    }
}

}  // namespace gyrocal::sim
