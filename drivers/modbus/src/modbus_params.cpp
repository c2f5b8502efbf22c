#include "gyrocal/drivers/modbus/modbus_params.hpp"

#include <filesystem>
#include <span>
#include <string>

#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers::modbus {

const char* const kTurntableParameters =
    "transport: tcp or rtu (tcp)\n"
    "host: tcp: controller address (127.0.0.1)\n"
    "port: tcp: controller port (502)\n"
    "device: rtu: serial device path (required for rtu)\n"
    "baud: rtu: bit rate (19200)\n"
    "parity: rtu: N, E or O (N)\n"
    "data_bits: rtu: 5 to 8 (8)\n"
    "stop_bits: rtu: 1 or 2 (1)\n"
    "unit_id: Modbus slave id (1)\n"
    "register_map: register map YAML, relative to the config's folder (required)\n"
    "response_timeout_ms: per request (500)\n"
    "retries: further attempts after a CRC, data or exception error (3)\n"
    "reconnect_backoff_ms: wait before a repeated reconnect, doubling (100)\n"
    "reconnect_backoff_max_ms: cap of that wait (5000)\n"
    "poll_interval_ms: between polls of a command's acknowledgement or a latch (20)\n"
    "command_timeout_ms: wait for a command's acknowledgement or a latch (1000)\n"
    "latch: command, hardware or none: how the position is latched at a trigger (command when "
    "the map has the latch fields)\n";

const char* const kEnvironmentParameters =
    "transport: rtu or tcp (rtu)\n"
    "host: tcp: sensor address (127.0.0.1)\n"
    "port: tcp: sensor port (502)\n"
    "device: rtu: serial device path (required for rtu)\n"
    "baud: rtu: bit rate (19200)\n"
    "parity: rtu: N, E or O (N)\n"
    "data_bits: rtu: 5 to 8 (8)\n"
    "stop_bits: rtu: 1 or 2 (1)\n"
    "unit_id: Modbus slave id (1)\n"
    "register_map: register map YAML with temperature_c and humidity_pct (required)\n"
    "response_timeout_ms: per request (500)\n"
    "retries: further attempts after a CRC, data or exception error (3)\n"
    "reconnect_backoff_ms: wait before a repeated reconnect, doubling (100)\n"
    "reconnect_backoff_max_ms: cap of that wait (5000)\n";

namespace {

template <class T>
void set_int(YamlMapReader& r, const char* key, T& out, std::int64_t min, std::int64_t max) {
    if (auto v = r.integer(key, min, max)) {
        out = static_cast<T>(*v);
    }
}

void read_link(YamlMapReader& r, Transport default_transport, LinkConfig& link) {
    link.transport = default_transport;
    if (auto t = r.word("transport", {"tcp", "rtu"})) {
        link.transport = *t == "tcp" ? Transport::tcp : Transport::rtu;
    }
    if (link.transport == Transport::tcp) {
        if (auto h = r.string("host")) {
            link.host = *h;
        }
        set_int(r, "port", link.port, 1, 65535);
        set_int(r, "unit_id", link.unit_id, 0, 255);
    } else {
        if (auto d = r.string("device")) {
            link.device = *d;
        } else if (!r.has("device")) {
            r.error("device", "missing: the serial device of an rtu link");
        }
        set_int(r, "baud", link.baud, 50, 4000000);
        if (auto p = r.word("parity", {"N", "E", "O"})) {
            link.parity = (*p)[0];
        }
        set_int(r, "data_bits", link.data_bits, 5, 8);
        set_int(r, "stop_bits", link.stop_bits, 1, 2);
        set_int(r, "unit_id", link.unit_id, 1, 247);
    }
    set_int(r, "response_timeout_ms", link.response_timeout_ms, 1, 60000);
    set_int(r, "retries", link.retries, 0, 10);
    set_int(r, "reconnect_backoff_ms", link.reconnect_backoff_ms, 0, 60000);
    set_int(r, "reconnect_backoff_max_ms", link.reconnect_backoff_max_ms, 0, 600000);
    if (link.reconnect_backoff_max_ms < link.reconnect_backoff_ms) {
        r.error("reconnect_backoff_max_ms", "must not be less than reconnect_backoff_ms");
    }
}

// The register map named by `register_map`, with the fields the driver needs.
std::optional<protocol::RegisterMap> read_map(YamlMapReader& r, const FactoryArgs& args,
                                              std::span<const char* const> required,
                                              DiagnosticSink& sink) {
    const auto path = r.string("register_map");
    if (!path) {
        if (!r.has("register_map")) {
            r.error("register_map", "missing: the register map file (e.g. turntable-modbus.yaml)");
        }
        return std::nullopt;
    }
    std::filesystem::path file{*path};
    if (file.is_relative() && args.host != nullptr) {
        file = args.host->config_dir / file;
    }
    protocol::RegisterMap map;
    try {
        map = protocol::load_register_map(file);
    } catch (const InputError& e) {
        r.error("register_map", "cannot use register map " + file.string() + ":");
        for (const auto& d : e.diagnostics()) {
            sink.add(d.where, d.field, d.message);
        }
        return std::nullopt;
    }
    bool complete = true;
    for (const char* name : required) {
        if (map.find(name) == nullptr) {
            r.error("register_map",
                    "register map " + file.string() + " has no field '" + name + "'");
            complete = false;
        }
    }
    return complete ? std::optional{std::move(map)} : std::nullopt;
}

YamlMapReader driver_reader(const FactoryArgs& args, DiagnosticSink& sink) {
    YamlMapReader r(args.params, args.instance + ".driver", args.file, sink);
    r.skip("type");
    if (args.host == nullptr || args.host->clock == nullptr) {
        sink.add({args.file, 0, 0}, args.instance + ".driver", "no station clock given");
    }
    return r;
}

}  // namespace

std::optional<TurntableConfig> parse_turntable_config(const FactoryArgs& args,
                                                      DiagnosticSink& sink) {
    const std::size_t before = sink.size();
    YamlMapReader r = driver_reader(args, sink);
    if (!r.valid()) {
        return std::nullopt;
    }
    TurntableConfig c;
    read_link(r, Transport::tcp, c.link);
    set_int(r, "poll_interval_ms", c.poll_interval_ms, 1, 10000);
    set_int(r, "command_timeout_ms", c.command_timeout_ms, 1, 600000);
    c.latch = read_latch_mode(r);
    auto map = read_map(r, args, ModbusTurntable::kRequiredFields, sink);
    r.reject_unknown();
    if (!map || sink.size() != before) {
        return std::nullopt;
    }
    c.map = std::move(*map);
    return c;
}

std::optional<EnvironmentConfig> parse_environment_config(const FactoryArgs& args,
                                                          DiagnosticSink& sink) {
    const std::size_t before = sink.size();
    YamlMapReader r = driver_reader(args, sink);
    if (!r.valid()) {
        return std::nullopt;
    }
    EnvironmentConfig c;
    read_link(r, Transport::rtu, c.link);
    auto map = read_map(r, args, ModbusEnvironmentSensor::kRequiredFields, sink);
    r.reject_unknown();
    if (!map || sink.size() != before) {
        return std::nullopt;
    }
    c.map = std::move(*map);
    return c;
}

}  // namespace gyrocal::drivers::modbus
