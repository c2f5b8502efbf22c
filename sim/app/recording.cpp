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
    // A tap stands in front of the table's recordable links: a TCP server, and the CAN
    // server on a unix socket; a pty has one end, so nothing can stand between.
    for (const LinkInfo& link : kLinks) {
        std::optional<std::string>& endpoint = endpoints_[link.link];
        const std::string name{link.name};
        if (!endpoint) {
            continue;
        }
        std::unique_ptr<WireTap> tap;
        if (link.recordable && link.endpoint == EndpointKind::tcp) {
            auto writer = std::make_unique<CaptureWriter>(
                dir, header(name, "tcp " + s.bind + ":" + std::to_string(s.modbus_tcp_port)));
            captures_.push_back(writer->path());
            tap = WireTap::tcp(s.bind, s.modbus_tcp_port, "127.0.0.1", port_of(*endpoint),
                               std::move(writer), clock);
        } else if (link.recordable && link.endpoint == EndpointKind::can &&
                   s.can_carrier == "unix") {
            auto writer = std::make_unique<CaptureWriter>(dir, header(name, "unix"));
            captures_.push_back(writer->path());
            tap = WireTap::unix_socket((runtime_dir / "can0.sock").string(), *endpoint,
                                       std::move(writer), clock);
        } else if (link.endpoint == EndpointKind::can) {
            not_recorded_.push_back(name + " (carrier " + s.can_carrier +
                                    "; only unix is recorded)");
        } else {
            not_recorded_.push_back(name + " (a pty)");
        }
        if (tap) {
            endpoint = tap->endpoint();
            taps_.push_back(std::move(tap));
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
