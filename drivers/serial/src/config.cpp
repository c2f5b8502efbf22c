#include "gyrocal/drivers/serial/config.hpp"

#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::drivers::serial {

const char* const kTurntableParameters =
    "device: serial device path, e.g. /dev/ttyUSB0 (required)\n"
    "baud: 1200 ... 230400 (115200)\n"
    "timeout_ms: reply timeout per request, ms (500)\n"
    "retries: further attempts after a timeout or a damaged reply (2)\n"
    "poll_interval_ms: station-clock step while waiting for a latched position (10)\n"
    "reconnect_ms: real time a hung-up device has to reappear at its path (5000)\n"
    "max_rate_deg_s: the table's rate limit, deg/s (300)\n"
    "accel_deg_s2: the table's acceleration, deg/s^2, 0 if unknown (0)\n"
    "latch: command (TRG at each trigger), hardware (a wired latch input) or none (command)\n";

const char* const kGyroParameters =
    "device: serial device path (required)\n"
    "baud: 1200 ... 230400 (115200)\n"
    "timeout_ms: acknowledgement timeout per command, ms (500)\n"
    "retries: further attempts after a timeout or a damaged acknowledgement (2)\n"
    "poll_interval_ms: station-clock step while waiting for a latched sample (10)\n"
    "reconnect_ms: real time a hung-up device has to reappear at its path (5000)\n"
    "counter_bits: the DAQ's counter width, 16 or 32 (32)\n";

const char* const kModemTriggerParameters =
    "device: serial device path whose modem line carries the trigger (required)\n"
    "line: rts or dtr (rts)\n"
    "pulse_ms: pulse width on the station clock, ms (1)\n"
    "active_low: the pulse drives the line low (false)\n";

namespace {

std::optional<std::string> read_device(YamlMapReader& r) {
    auto device = r.string("device");
    if (!device && !r.has("device")) {
        r.error("device", "missing: the serial device path is required");
    } else if (device && device->empty()) {
        r.error("device", "must not be empty");
        device.reset();
    }
    return device;
}

LinkParams read_link(YamlMapReader& r) {
    LinkParams p;
    auto device = read_device(r);
    if (device) {
        p.device = *device;
    }
    if (auto baud = r.integer("baud", 1, 4'000'000)) {
        if (is_supported_baud(*baud)) {
            p.baud = *baud;
        } else {
            r.error("baud", "unsupported baud rate " + std::to_string(*baud) +
                                " (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400)");
        }
    }
    if (auto v = r.integer("timeout_ms", 1, 60'000)) {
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
    return p;
}

// The steps every driver's parameter block shares: a mapping, `type` already known to the
// registry, the driver's own keys (read_keys), no unknown key, and nothing at all returned
// when any of it was wrong.
template <class Params, class ReadKeys>
std::optional<Params> read_params(const YAML::Node& node, const std::string& prefix,
                                  const std::string& file, DiagnosticSink& sink,
                                  ReadKeys&& read_keys) {
    const std::size_t before = sink.size();
    YamlMapReader r(node, prefix, file, sink);
    if (!r.valid()) {
        return std::nullopt;
    }
    r.skip("type");
    Params p;
    read_keys(r, p);
    r.reject_unknown();
    if (sink.size() != before) {
        return std::nullopt;
    }
    return p;
}

}  // namespace

std::optional<TurntableParams> read_turntable_params(const YAML::Node& node,
                                                     const std::string& prefix,
                                                     const std::string& file,
                                                     DiagnosticSink& sink) {
    return read_params<TurntableParams>(
        node, prefix, file, sink, [](YamlMapReader& r, TurntableParams& p) {
            p.link = read_link(r);
            if (auto v = r.number("max_rate_deg_s", 1e-6, 10'000.0)) {
                p.max_rate_deg_s = *v;
            }
            if (auto v = r.number("accel_deg_s2", 0.0, 1e6)) {
                p.accel_deg_s2 = *v;
            }
            if (auto m = read_latch_mode(r)) {
                p.latch = *m;
            }
        });
}

std::optional<GyroParams> read_gyro_params(const YAML::Node& node, const std::string& prefix,
                                           const std::string& file, DiagnosticSink& sink) {
    return read_params<GyroParams>(node, prefix, file, sink, [](YamlMapReader& r, GyroParams& p) {
        p.link = read_link(r);
        if (auto bits = r.integer("counter_bits", 1, 64)) {
            if (*bits == 16 || *bits == 32) {
                p.counter_bits = static_cast<int>(*bits);
            } else {
                r.error("counter_bits", "must be 16 or 32, got " + std::to_string(*bits));
            }
        }
    });
}

std::optional<ModemTriggerParams> read_modem_trigger_params(const YAML::Node& node,
                                                            const std::string& prefix,
                                                            const std::string& file,
                                                            DiagnosticSink& sink) {
    return read_params<ModemTriggerParams>(
        node, prefix, file, sink, [](YamlMapReader& r, ModemTriggerParams& p) {
            if (auto device = read_device(r)) {
                p.device = *device;
            }
            if (auto line = r.word("line", {"rts", "dtr"})) {
                p.line = *line == "rts" ? ModemLine::rts : ModemLine::dtr;
            }
            if (auto v = r.number("pulse_ms", 0.001, 10'000.0)) {
                p.pulse_ms = *v;
            }
            if (auto v = r.boolean("active_low")) {
                p.active_low = *v;
            }
        });
}

}  // namespace gyrocal::drivers::serial
