#include <filesystem>

#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/drivers/serial/serial_link.hpp"
#include "gyrocal/drivers/stream/stream_turntable.hpp"

namespace gyrocal::drivers::stream {

const char* const kStreamTurntableParameters =
    "protocol: the protocol file, relative to the station file's folder (required)\n"
    "device: serial device path, e.g. /dev/ttyUSB0 (this or tcp)\n"
    "tcp: HOST:PORT of a controller on the network (this or device)\n"
    "baud: 1200 ... 230400, with device (115200)\n"
    "timeout_ms: reply timeout per request, ms (the protocol file's)\n"
    "retries: further attempts after a timeout or a damaged reply (the protocol file's)\n"
    "poll_interval_ms: station-clock step while waiting for a latched position (10)\n"
    "reconnect_ms: real time a hung-up device has to come back (5000)\n"
    "max_rate_deg_s: the table's rate limit, deg/s (300)\n"
    "accel_deg_s2: the table's acceleration, deg/s^2, 0 if unknown (0)\n"
    "latch: command, hardware or none (none)\n";

std::optional<StreamParams> read_stream_params(const YAML::Node& node, const std::string& prefix,
                                               const std::string& file, DiagnosticSink& sink) {
    const std::size_t before = sink.size();
    YamlMapReader r(node, prefix, file, sink);
    if (!r.valid()) {
        return std::nullopt;
    }
    r.skip("type");
    StreamParams p;
    if (auto proto = r.string("protocol")) {
        std::filesystem::path path{*proto};
        if (path.is_relative() && !file.empty()) {
            path = std::filesystem::path{file}.parent_path() / path;
        }
        p.protocol_path = path.lexically_normal().string();
    } else if (!r.has("protocol")) {
        r.error("protocol", "missing: the protocol file is required");
    }
    auto device = r.string("device");
    auto tcp = r.string("tcp");
    if (device && tcp) {
        r.error("tcp", "give device or tcp, not both");
    } else if (!device && !tcp && !r.has("device") && !r.has("tcp")) {
        r.error("device", "missing: a serial device (device:) or a TCP endpoint (tcp:)");
    }
    if (device) {
        if (device->empty()) {
            r.error("device", "must not be empty");
        }
        p.device = *device;
    }
    if (tcp) {
        const auto colon = tcp->rfind(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == tcp->size()) {
            r.error("tcp", "expected HOST:PORT, got '" + *tcp + "'");
        } else {
            p.tcp_host = tcp->substr(0, colon);
            p.tcp_port = tcp->substr(colon + 1);
        }
    }
    if (auto baud = r.integer("baud", 1, 4'000'000)) {
        if (serial::is_supported_baud(*baud)) {
            p.baud = *baud;
        } else {
            r.error("baud", "unsupported baud rate " + std::to_string(*baud));
        }
    }
    if (auto v = r.integer("timeout_ms", 1, kMaxTimeoutMs)) {
        p.timeout_ms = static_cast<int>(*v);
    }
    if (auto v = r.integer("retries", 0, 10)) {
        p.retries = static_cast<int>(*v);
    }
    if (auto v = r.integer("poll_interval_ms", 1, 10'000)) {
        p.poll_interval_ms = static_cast<int>(*v);
    }
    if (auto v = r.integer("reconnect_ms", 0, 600'000)) {
        p.reconnect_ms = static_cast<int>(*v);
    }
    if (auto v = r.number("max_rate_deg_s", 1e-6, 10'000.0)) {
        p.max_rate_deg_s = *v;
    }
    if (auto v = r.number("accel_deg_s2", 0.0, 1e6)) {
        p.accel_deg_s2 = *v;
    }
    if (auto m = read_latch_mode(r)) {
        p.latch = *m;
    }
    r.reject_unknown();
    if (sink.size() != before) {
        return std::nullopt;
    }
    return p;
}

}  // namespace gyrocal::drivers::stream
