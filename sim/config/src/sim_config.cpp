#include "gyrocal/sim/sim_config.hpp"

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/yaml_reader.hpp"

namespace gyrocal::sim {

namespace {

template <class T>
void set(std::optional<T> v, T& out) {
    if (v) {
        out = *v;
    }
}

std::optional<Pointing> pointing_word(YamlMapReader& r, std::string_view key) {
    if (const auto w = r.word(key, {"up", "north", "south", "east", "west"})) {
        return parse_pointing(*w);
    }
    return std::nullopt;
}

void read_turntable(YamlMapReader r, TurntableParams& t, GyroParams& g) {
    set(r.number("max_rate_deg_s", 1e-3, 3600.0), t.max_rate_deg_s);
    set(r.number("accel_deg_s2", 1e-3, 1e5), t.accel_deg_s2);
    set(r.number("estop_decel_deg_s2", 1e-3, 1e6), t.estop_decel_deg_s2);
    set(r.number("positioning_error_arcsec", 0.0, 3600.0), t.positioning_error_arcsec);
    set(r.number("rate_error", 0.0, 0.1), t.rate_error);
    set(r.number("wobble_arcsec", 0.0, 3600.0), g.wobble_arcsec);
    set(r.number("in_position_window_arcsec", 0.0, 3600.0), t.in_position_window_arcsec);
    set(r.number("pointing_time_s", 0.0, 3600.0), t.pointing_time_s);
    set(r.boolean("motorised_pointing"), t.motorised_pointing);
    set(pointing_word(r, "initial_pointing"), t.initial_pointing);
    r.reject_unknown();
}

void read_gyro(YamlMapReader r, GyroParams& g) {
    set(r.number("k_nominal", 1.0, 1e9), g.k_nominal);
    set(r.number("scale_factor_error_ppm", -1e5, 1e5), g.scale_factor_error_ppm);
    set(r.number("nonlinearity_arcsec", -3600.0, 3600.0), g.nonlinearity_arcsec);
    set(r.number("bias_deg_h", -1e4, 1e4), g.bias_deg_h);
    set(r.number("bias_instability_deg_h", 0.0, 1e4), g.bias_instability_deg_h);
    set(r.number("bias_correlation_s", 1e-3, 1e7), g.bias_correlation_s);
    set(r.number("arw_deg_rt_h", 0.0, 100.0), g.arw_deg_rt_h);
    set(r.number("tilt_deg", 0.0, 10.0), g.tilt_deg);
    set(r.number("tilt_azimuth_deg", -360.0, 360.0), g.tilt_azimuth_deg);
    set(r.number("rate_error_ppm_per_100dps", -1e4, 1e4), g.rate_error_ppm_per_100dps);
    if (const auto bits = r.integer("counter_bits", 16, 32)) {
        if (*bits != 16 && *bits != 32) {
            r.error("counter_bits", "must be 16 or 32");
        } else {
            g.counter_bits = static_cast<int>(*bits);
        }
    }
    if (const auto start = r.integer("counter_start", 0, 4294967295LL)) {
        g.counter_start = static_cast<std::uint32_t>(*start);
    }
    if (const auto n = r.integer("interpolation", 1, 1 << 20)) {
        g.interpolation = static_cast<int>(*n);
    }
    set(r.number("stream_rate_hz", 0.0, 10000.0), g.stream_rate_hz);
    YamlMapReader c = r.child("compensation");
    if (const auto mode = c.word("mode", {"none", "tracking", "fixed"})) {
        g.compensation.mode = *mode == "none"       ? EarthCompensation::Mode::none
                              : *mode == "tracking" ? EarthCompensation::Mode::tracking
                                                    : EarthCompensation::Mode::fixed;
    }
    set(pointing_word(c, "pointing"), g.compensation.pointing);
    set(c.number("latitude_deg", -90.0, 90.0), g.compensation.latitude_deg);
    c.reject_unknown();
    // Issue 27 item 5: the Allan-deviation terms, so a test can check the analysis recovers
    // what it was given. They replace the legacy ARW and Gauss–Markov bias (params.hpp).
    if (r.has("noise")) {
        YamlMapReader n = r.child("noise");
        g.noise.given = true;
        set(n.number("arw_deg_sqrt_h", 0.0, 100.0), g.noise.arw_deg_sqrt_h);
        set(n.number("bias_instability_deg_h", 0.0, 1e4), g.noise.bias_instability_deg_h);
        set(n.number("rrw_deg_h_sqrt_h", 0.0, 1e4), g.noise.rrw_deg_h_sqrt_h);
        set(n.number("quantization_counts", 0.0, 1e6), g.noise.quantization_counts);
        n.reject_unknown();
        g.arw_deg_rt_h = g.noise.arw_deg_sqrt_h;
        g.bias_instability_deg_h = 0.0;
    }
    r.reject_unknown();
}

void read_environment(YamlMapReader r, EnvironmentParams& e) {
    set(r.number("temperature_c", -50.0, 100.0), e.temperature_c);
    set(r.number("temperature_drift_c_h", -100.0, 100.0), e.temperature_drift_c_h);
    set(r.number("temperature_swing_c", 0.0, 50.0), e.temperature_swing_c);
    set(r.number("temperature_swing_period_s", 0.0, 1e7), e.temperature_swing_period_s);
    set(r.number("humidity_pct", 0.0, 100.0), e.humidity_pct);
    set(r.number("humidity_drift_pct_h", -100.0, 100.0), e.humidity_drift_pct_h);
    r.reject_unknown();
}

bool enabled(YamlMapReader& server) {
    const auto e = server.boolean("enabled");
    return e.value_or(true);
}

void read_servers(YamlMapReader r, ServerConfig& s, const std::filesystem::path& dir) {
    set(r.string("bind"), s.bind);
    if (s.bind != "127.0.0.1" && s.bind != "localhost") {
        r.error("bind", "the simulator serves loopback only (127.0.0.1 or localhost)");
    }
    if (const auto id = r.integer("turntable_unit_id", 1, 247)) {
        s.turntable_unit_id = static_cast<int>(*id);
    }
    // One child per link of the table (sim/links), each with `enabled` and its own keys.
    for (const LinkInfo& link : kLinks) {
        YamlMapReader m = r.child(link.name);
        s.enabled[link.link] = enabled(m);
        switch (link.link) {
            case Link::modbus_tcp:
                if (const auto port = m.integer("port", 0, 65535)) {
                    s.modbus_tcp_port = static_cast<int>(*port);
                }
                break;
            case Link::can:
                set(m.word("carrier", {"socketpair", "unix", "socketcan"}), s.can_carrier);
                set(m.string("interface"), s.can_interface);
                break;
            case Link::env_rtu:
                if (const auto id = m.integer("unit_id", 1, 247)) {
                    s.env_unit_id = static_cast<int>(*id);
                }
                break;
            case Link::modbus_rtu:
            case Link::line:
            case Link::serial_gyro:
                break;
        }
        m.reject_unknown();
    }
    const auto path_of = [&](std::string_view key, const char* fallback) {
        const auto text = r.string(key);
        std::filesystem::path p =
            text ? std::filesystem::path{*text} : std::filesystem::path{"protocols"} / fallback;
        return p.is_absolute() ? p : dir / p;
    };
    s.turntable_map = path_of("turntable_map", "turntable-modbus.yaml");
    s.env_map = path_of("env_map", "env-modbus.yaml");
    s.gyro_can_layout = path_of("gyro_can_layout", "gyro-can.yaml");
    r.reject_unknown();
}

std::optional<ExcursionSettings> read_excursion(YamlMapReader& r, std::string_view key,
                                                std::string_view delta_key, double delta_max) {
    if (!r.has(key)) {
        r.skip(key);
        return std::nullopt;
    }
    YamlMapReader e = r.child(key);
    ExcursionSettings x;
    set(e.number("start_s", 0.0, 1e9), x.start_s);
    set(e.number(delta_key, -delta_max, delta_max), x.delta);
    set(e.number("ramp_s", 0.0, 1e6), x.ramp_s);
    set(e.number("hold_s", 0.0, 1e7), x.hold_s);
    e.reject_unknown();
    return x;
}

// sim.faults.link_loss: a list of { device, start_s, duration_s }.
void read_link_loss(const YAML::Node& list, const std::string& file, DiagnosticSink& sink,
                    std::vector<LinkLossWindow>& out) {
    using drivers::DeviceKind;
    if (list.IsNull()) {
        return;
    }
    if (!list.IsSequence()) {
        sink.add(yaml_location(file, list.Mark()), "sim.faults.link_loss",
                 "expected a list of { device, start_s, duration_s }");
        return;
    }
    std::size_t index = 0;
    for (const YAML::Node& entry : list) {
        YamlMapReader e(entry, "sim.faults.link_loss[" + std::to_string(index++) + "]", file, sink);
        LinkLossWindow w;
        const auto device = e.word("device", {"turntable", "gyro", "trigger", "environment"});
        const auto start = e.number("start_s", 0.0, 1e9);
        const auto duration = e.number("duration_s", 0.0, 1e9);
        e.reject_unknown();
        if (!e.valid()) {
            continue;
        }
        for (const char* key : {"device", "start_s", "duration_s"}) {
            if (!e.has(key)) {
                e.error(key, std::string{"missing '"} + key + "'");
            }
        }
        if (!device || !start || !duration) {
            continue;
        }
        w.device = *device == "turntable" ? DeviceKind::turntable
                   : *device == "gyro"    ? DeviceKind::gyro
                   : *device == "trigger" ? DeviceKind::trigger
                                          : DeviceKind::environment;
        w.start_s = *start;
        w.duration_s = *duration;
        out.push_back(w);
    }
}

// sim.faults.gyro_status: a list of { status: warmup | fault | lose_frame, start_s, duration_s }.
void read_gyro_status(const YAML::Node& list, const std::string& file, DiagnosticSink& sink,
                      std::vector<GyroStatusWindow>& out) {
    if (list.IsNull()) {
        return;
    }
    if (!list.IsSequence()) {
        sink.add(yaml_location(file, list.Mark()), "sim.faults.gyro_status",
                 "expected a list of { status, start_s, duration_s }");
        return;
    }
    std::size_t index = 0;
    for (const YAML::Node& entry : list) {
        YamlMapReader e(entry, "sim.faults.gyro_status[" + std::to_string(index++) + "]", file,
                        sink);
        const auto status = e.word("status", {"warmup", "fault", "lose_frame"});
        const auto start = e.number("start_s", 0.0, 1e9);
        const auto duration = e.number("duration_s", 0.0, 1e9);
        e.reject_unknown();
        for (const char* key : {"status", "start_s", "duration_s"}) {
            if (e.valid() && !e.has(key)) {
                e.error(key, std::string{"missing '"} + key + "'");
            }
        }
        if (!status || !start || !duration) {
            continue;
        }
        GyroStatusWindow w;
        w.start_s = *start;
        w.duration_s = *duration;
        if (*status == "lose_frame") {
            w.lose_frame = true;
        } else {
            w.bits = *status == "fault" ? protocol::kStatusFault : protocol::kStatusWarmup;
        }
        out.push_back(w);
    }
}

void read_faults(YamlMapReader r, const YAML::Node& node, DiagnosticSink& sink, InitialFaults& f) {
    const auto count = [](YamlMapReader& l, std::string_view key, int& out) {
        if (const auto v = l.integer(key, 0, 1000000)) {
            out = static_cast<int>(*v);
        }
    };
    for (const LinkInfo& link : kLinks) {
        if (!r.has(link.name)) {
            r.skip(link.name);
            continue;
        }
        YamlMapReader l = r.child(link.name);
        LinkFaultSettings s;
        count(l, "drop_replies", s.drop_replies);
        if (const auto v = l.integer("delay_ms", 0, 60000)) {
            s.delay_ms = static_cast<int>(*v);
        }
        count(l, "corrupt_replies", s.corrupt_replies);
        count(l, "exception_replies", s.exception_replies);
        count(l, "garbage_replies", s.garbage_replies);
        count(l, "close_next", s.close_next);
        set(l.boolean("silent"), s.silent);
        count(l, "lose_frames", s.lose_frames);
        count(l, "error_frames", s.error_frames);
        l.reject_unknown();
        f.links[link.link] = s;
    }
    if (const auto v = r.integer("counter_before_wrap", 0, 4294967295LL)) {
        f.counter_before_wrap = static_cast<std::uint32_t>(*v);
    }
    f.temperature_excursion = read_excursion(r, "temperature_excursion", "delta_c", 50.0);
    f.humidity_excursion = read_excursion(r, "humidity_excursion", "delta_pct", 100.0);
    set(r.boolean("estop_pressed"), f.estop_pressed);
    r.skip("link_loss");
    if (node.IsMap() && node["link_loss"].IsDefined()) {
        read_link_loss(node["link_loss"], r.file(), sink, f.link_loss);
    }
    r.skip("gyro_status");
    if (node.IsMap() && node["gyro_status"].IsDefined()) {
        read_gyro_status(node["gyro_status"], r.file(), sink, f.gyro_status);
    }
    r.reject_unknown();
}

}  // namespace

void schedule_faults(SimStation& station, const InitialFaults& faults) {
    if (const auto& e = faults.temperature_excursion) {
        station.add_temperature_excursion(Excursion{e->start_s, e->delta, e->ramp_s, e->hold_s});
    }
    if (const auto& e = faults.humidity_excursion) {
        station.add_humidity_excursion(Excursion{e->start_s, e->delta, e->ramp_s, e->hold_s});
    }
    for (const auto& w : faults.link_loss) {
        station.add_link_loss(w);
    }
    for (const auto& w : faults.gyro_status) {
        station.add_gyro_status(w);
    }
}

SimConfig load_sim_config(const std::filesystem::path& path) {
    const std::string file = path.string();
    // Read once: the capture header records the hash of the very bytes parsed.
    const std::string text = read_yaml_text(file);
    SimConfig config = parse_sim_config(parse_yaml(text, file), file, path.parent_path());
    config.sha256 = sha256_hex(text);
    return config;
}

SimConfig parse_sim_config(const YAML::Node& root, const std::string& file,
                           const std::filesystem::path& config_dir) {
    DiagnosticSink sink;
    SimConfig config;
    config.source = file;
    YamlMapReader top(root, "", file, sink);
    if (!root.IsMap()) {
        throw InputError(Diagnostic{yaml_location(file, root.Mark()), "",
                                    "a station file is a YAML mapping with a sim: section"});
    }
    {
        YamlMapReader site = top.child("site");
        set(site.number("latitude_deg", -90.0, 90.0), config.params.site.latitude_deg);
        // The rest of site: belongs to the station config.
    }
    if (!top.has("sim")) {
        sink.add(yaml_location(file, root.Mark()), "sim",
                 "no sim: section: this station file does not describe a simulator");
        sink.throw_if_any();
    }
    YamlMapReader sim = top.child("sim");
    if (const auto seed = sim.integer("seed", 0, INT64_MAX)) {
        config.params.seed = static_cast<std::uint64_t>(*seed);
    }
    set(sim.boolean("run_scoped"), config.params.run_scoped);
    set(sim.boolean("coupled_trigger"), config.params.coupled_trigger);
    read_turntable(sim.child("turntable"), config.params.turntable, config.params.gyro);
    read_gyro(sim.child("gyro"), config.params.gyro);
    read_environment(sim.child("environment"), config.params.environment);
    read_servers(sim.child("servers"), config.servers, config_dir);
    const YAML::Node sim_node = root["sim"];
    // (A missing key of a const node is an invalid node, usable only through IsDefined().)
    const bool has_faults = sim_node.IsMap() && sim_node["faults"].IsDefined();
    const YAML::Node faults_node = has_faults ? sim_node["faults"] : YAML::Node{};
    read_faults(sim.child("faults"), faults_node, sink, config.faults);
    sim.reject_unknown();
    sink.throw_if_any();
    return config;
}

}  // namespace gyrocal::sim
