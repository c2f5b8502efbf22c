#include "gyrocal/daemon/config.hpp"

#include <sys/un.h>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::daemon {

namespace {

std::filesystem::path resolve(const std::filesystem::path& base, const std::string& p) {
    const std::filesystem::path path{p};
    return path.is_absolute() ? path : (base / path).lexically_normal();
}

}  // namespace

DaemonConfig load_daemon_config(const std::filesystem::path& file) {
    const std::string name = file.string();
    const YAML::Node root = load_yaml_file(name);
    const std::filesystem::path base = std::filesystem::absolute(file).parent_path();
    DiagnosticSink sink;
    DaemonConfig c;
    c.source = name;
    YamlMapReader r(root, "", name, sink);
    if (!r.valid()) {
        sink.add(yaml_location(name, root.Mark()), "", "the configuration must be a mapping");
        sink.throw_if_any();
    }
    const auto required_path = [&](std::string_view key, std::filesystem::path& out) {
        if (const auto v = r.string(key)) {
            out = resolve(base, *v);
        } else if (!r.has(key)) {
            r.error(key, "'" + std::string{key} + "' is required");
        }
    };
    required_path("socket", c.socket);
    // bind() takes at most sun_path's bytes, its NUL included: a longer path would pass here
    // and fail at start (issue 30 item 11).
    if (constexpr std::size_t kSunPath = sizeof(sockaddr_un::sun_path);
        c.socket.native().size() >= kSunPath) {
        r.error("socket", "'" + c.socket.string() + "' is " +
                              std::to_string(c.socket.native().size()) +
                              " bytes long; a Unix socket's path has at most " +
                              std::to_string(kSunPath - 1));
    }
    required_path("database", c.database);
    c.tokens_file = c.database.parent_path() / "tokens.json";
    required_path("stations", c.stations);
    required_path("procedures", c.procedures);
    c.socket_group = r.string("socket_group");
    if (const auto lab = r.string("laboratory")) {
        try {
            c.laboratory = station::load_laboratory(resolve(base, *lab));
        } catch (const InputError& e) {
            for (const auto& d : e.diagnostics()) {
                sink.add(d.where, d.field, d.message);
            }
        }
    }
    if (const auto p = r.string("plugins")) {
        c.plugins = resolve(base, *p);
    }
    // Issue 30 item 2: the key that signs every chain head, outside the journal.
    c.station_key = c.database.parent_path() / "station-key.pem";
    if (const auto p = r.string("station_key")) {
        c.station_key = resolve(base, *p);
    }
    // Issue 30 item 3: the laboratory's key that signs each issued DCC.
    c.dcc_key = c.database.parent_path() / "dcc-key.pem";
    if (const auto p = r.string("dcc_key")) {
        c.dcc_key = resolve(base, *p);
    }
    if (const auto v = r.number("sim_speed", 0.0, 1e9)) {
        c.sim_speed = *v;
    }
    if (const auto v = r.number("watchdog_stall_s", 1.0, 86400.0)) {
        c.watchdog_stall_s = *v;
    }
    if (const auto v = r.boolean("preflight_before_start")) {
        c.preflight_before_start = *v;
    }
    if (const auto v = r.number("environment_sample_s", 1.0, 3600.0)) {
        c.environment_sample_s = *v;
    }
    if (const auto v = r.integer("subscriber_queue_kib", 16, 1 << 20)) {
        c.subscriber_queue_bytes = static_cast<std::size_t>(*v) * 1024U;
    }
    YamlMapReader clients = r.child("clients");
    if (const auto v = clients.integer("max_connections", 1, 65536)) {
        c.clients.max_connections = static_cast<std::size_t>(*v);
    }
    if (const auto v = clients.number("idle_s", 1.0, 86400.0 * 7)) {
        c.clients.idle_s = *v;
    }
    if (const auto v = clients.number("partial_line_s", 0.1, 3600.0)) {
        c.clients.partial_line_s = *v;
    }
    if (const auto v = clients.integer("reply_queue_kib", 64, 1 << 20)) {
        c.clients.reply_queue_bytes = static_cast<std::size_t>(*v) * 1024U;
    }
    if (const auto v = clients.integer("total_reply_kib", 64, 1 << 22)) {
        c.clients.total_reply_bytes = static_cast<std::size_t>(*v) * 1024U;
    }
    if (c.clients.reply_queue_bytes > c.clients.total_reply_bytes) {
        clients.error("reply_queue_kib", "one client's queue cannot exceed total_reply_kib");
    }
    clients.reject_unknown();
    if (r.has("http")) {
        YamlMapReader h = r.child("http");
        http::HttpConfig hc;
        hc.subscriber_queue_bytes = c.subscriber_queue_bytes;
        if (const auto v = h.string("listen")) {
            std::string why;
            if (const auto a = http::parse_listen(*v, why)) {
                hc.host = a->host;
                hc.port = a->port;
            } else {
                h.error("listen", "'" + *v + "': " + why);
            }
        } else if (!h.has("listen")) {
            h.error("listen", "http: needs listen: HOST:PORT (e.g. 127.0.0.1:8470)");
        }
        if (h.has("tls")) {
            YamlMapReader t = h.child("tls");
            http::TlsFiles files;
            if (const auto v = t.string("cert")) {
                files.cert = resolve(base, *v);
            } else if (!t.has("cert")) {
                t.error("cert", "tls: needs cert: FILE (PEM)");
            }
            if (const auto v = t.string("key")) {
                files.key = resolve(base, *v);
            } else if (!t.has("key")) {
                t.error("key", "tls: needs key: FILE (PEM)");
            }
            t.reject_unknown();
            hc.tls = files;
        }
        if (h.has("allow")) {
            // A list of networks; each checked here so a typo is file:line:col, not a log line.
            h.skip("allow");
            const YAML::Node list = root["http"]["allow"];
            if (!list.IsSequence() || list.size() == 0 || list.size() > 64) {
                h.error("allow",
                        "allow: a list of 1 to 64 networks, e.g. [127.0.0.0/8, 10.1.2.0/24]");
            } else {
                hc.allow.clear();
                for (const auto& item : list) {
                    std::string why;
                    const std::string text = item.IsScalar() ? item.Scalar() : "";
                    if (!item.IsScalar() || !http::valid_network(text, why)) {
                        sink.add(yaml_location(name, item.Mark()), "http.allow",
                                 "'" + text + "': " + (why.empty() ? "not a network" : why));
                    } else {
                        hc.allow.push_back(text);
                    }
                }
            }
        }
        if (const auto v = h.string("tokens")) {
            c.tokens_file = resolve(base, *v);
        }
        if (const auto v = h.integer("max_connections", 1, 4096)) {
            hc.max_connections = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_connections_per_client", 1, 4096)) {
            hc.max_connections_per_client = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_connections_per_token", 1, 4096)) {
            hc.max_connections_per_token = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_streams", 1, 4096)) {
            hc.max_streams = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_streams_per_client", 1, 4096)) {
            hc.max_streams_per_client = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_streams_per_token", 1, 4096)) {
            hc.max_streams_per_token = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("reserved_connections", 0, 64)) {
            hc.reserved_connections = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.number("header_s", 0.1, 300.0)) {
            hc.header_s = *v;
        }
        if (const auto v = h.integer("max_request_bytes", 1024, 16 << 20)) {
            hc.max_request_bytes = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.integer("max_header_fields", 8, 1000)) {
            hc.max_header_fields = static_cast<std::size_t>(*v);
        }
        if (const auto v = h.number("idle_s", 1.0, 86400.0)) {
            hc.idle_s = *v;
        }
        h.reject_unknown();
        c.http = hc;
    }
    YamlMapReader log = r.child("log");
    if (const auto v = log.word("level", {"trace", "debug", "info", "warn", "error"})) {
        c.log.level = *v;
    }
    if (const auto v = log.word("sink", {"stderr", "journald", "file"})) {
        c.log.sink = *v;
    }
    if (const auto v = log.string("file")) {
        c.log.file = resolve(base, *v);
    }
    if (const auto v = log.number("max_size_mb", 0.01, 100000.0)) {
        c.log.max_size_mb = *v;
    }
    if (const auto v = log.integer("max_files", 1, 1000)) {
        c.log.max_files = static_cast<int>(*v);
    }
    if (c.log.sink == "file" && c.log.file.empty()) {
        log.error("file", "log.sink is file but log.file is not given");
    }
    log.reject_unknown();
    YamlMapReader s = r.child("suspenders");
    auto& l = c.suspenders;
    const auto num = [&](std::string_view key, double& out, double lo, double hi) {
        if (const auto v = s.number(key, lo, hi)) {
            out = *v;
        }
    };
    num("temperature_low_c", l.temperature_low_c, -50.0, 100.0);
    num("temperature_high_c", l.temperature_high_c, -50.0, 100.0);
    num("temperature_hysteresis_c", l.temperature_hysteresis_c, 0.0, 10.0);
    num("max_drift_c_h", l.max_drift_c_h, 0.0, 100.0);
    num("drift_hysteresis_c_h", l.drift_hysteresis_c_h, 0.0, 100.0);
    num("drift_window_s", l.drift_window_s, 1.0, 86400.0);
    num("humidity_low_pct", l.humidity_low_pct, 0.0, 100.0);
    num("humidity_high_pct", l.humidity_high_pct, 0.0, 100.0);
    num("humidity_hysteresis_pct", l.humidity_hysteresis_pct, 0.0, 50.0);
    num("settle_s", l.settle_s, 0.0, 86400.0);
    num("poll_s", l.poll_s, 0.1, 3600.0);
    num("link_settle_s", l.link_settle_s, 0.0, 3600.0);
    num("link_poll_s", l.link_poll_s, 0.1, 60.0);
    if (l.temperature_low_c + 2 * l.temperature_hysteresis_c >= l.temperature_high_c) {
        s.error("temperature_high_c",
                "the temperature band must be wider than twice its hysteresis");
    }
    if (l.drift_hysteresis_c_h >= l.max_drift_c_h) {
        s.error("drift_hysteresis_c_h",
                "the drift hysteresis must be below max_drift_c_h, or a drift could never clear");
    }
    if (l.humidity_low_pct + 2 * l.humidity_hysteresis_pct >= l.humidity_high_pct) {
        s.error("humidity_high_pct", "the humidity band must be wider than twice its hysteresis");
    }
    s.reject_unknown();
    r.skip("alerts");
    if (r.has("alerts")) {
        try {
            c.alerts = alerts::parse_alerts(root["alerts"], name);
        } catch (const InputError& e) {
            for (const auto& d : e.diagnostics()) {
                sink.add(d.where, d.field, d.message);
            }
        }
    }
    r.reject_unknown();
    sink.throw_if_any();
    return c;
}

}  // namespace gyrocal::daemon
