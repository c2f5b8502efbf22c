#include "gyrocal/session/device_stats.hpp"

#include <map>

namespace gyrocal::session {

namespace {

// The counters, by name, in the order they are shown.
template <class F>
void each_count(F&& f) {
    f("requests", &drivers::DeviceStats::requests);
    f("errors", &drivers::DeviceStats::errors);
    f("timeouts", &drivers::DeviceStats::timeouts);
    f("retries", &drivers::DeviceStats::retries);
    f("reconnects", &drivers::DeviceStats::reconnects);
    f("frames_lost", &drivers::DeviceStats::frames_lost);
    f("frames_duplicate", &drivers::DeviceStats::frames_duplicate);
    f("frames_late", &drivers::DeviceStats::frames_late);
    f("garbage", &drivers::DeviceStats::garbage);
    f("bad_checksums", &drivers::DeviceStats::bad_checksums);
}

}  // namespace

std::vector<RoleDevice> station_roles(const drivers::StationDevices& d) {
    std::vector<RoleDevice> out;
    const auto add = [&](const char* role, const drivers::Device* device) {
        if (device != nullptr) {
            out.push_back({role, device});
        }
    };
    add("turntable", d.turntable.get());
    add("gyro", d.gyro.get());
    add("trigger", d.trigger.get());
    add("environment", d.environment.get());
    return out;
}

drivers::DeviceStats stats_since(const drivers::DeviceStats& now,
                                 const drivers::DeviceStats& before) {
    drivers::DeviceStats d;
    each_count([&](const char*, auto member) {
        // A device made afresh (a reconnect that remade it) starts from zero again.
        d.*member = now.*member >= before.*member ? now.*member - before.*member : now.*member;
    });
    d.last_latency_ms = now.last_latency_ms;
    d.max_latency_ms = now.max_latency_ms;
    if (now.last_error != before.last_error) {
        d.last_error = now.last_error;
    }
    return d;
}

void add_stats(drivers::DeviceStats& sum, const drivers::DeviceStats& more) {
    each_count([&](const char*, auto member) { sum.*member += more.*member; });
    if (!more.last_error.empty()) {
        sum.last_error = more.last_error;
    }
}

nlohmann::ordered_json stats_json(const drivers::DeviceStats& s, bool latency) {
    nlohmann::ordered_json j;
    each_count([&](const char* name, auto member) { j[name] = s.*member; });
    if (latency) {
        j["last_latency_ms"] = s.last_latency_ms;
        j["max_latency_ms"] = s.max_latency_ms;
    }
    j["last_error"] = s.last_error;
    return j;
}

nlohmann::ordered_json stats_totals(const std::vector<journal::RunDeviceStats>& runs) {
    struct Total {
        std::string device;
        std::size_t runs = 0;
        drivers::DeviceStats stats;
    };
    std::vector<std::string> order;
    std::map<std::string, Total> totals;
    for (const auto& r : runs) {
        auto [it, inserted] = totals.try_emplace(r.role);
        if (inserted) {
            order.push_back(r.role);
        }
        it->second.device = r.device;
        ++it->second.runs;
        add_stats(it->second.stats, r.stats);
    }
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& role : order) {
        const Total& t = totals.at(role);
        nlohmann::ordered_json j{{"role", role}, {"device", t.device}, {"runs", t.runs}};
        j.update(stats_json(t.stats, false));
        out.push_back(std::move(j));
    }
    return out;
}

std::string stats_line(const nlohmann::ordered_json& stats) {
    std::string line = "requests " + std::to_string(stats.value("requests", 0ULL));
    each_count([&](const char* name, auto) {
        const std::string key = name;
        if (key == "requests") {
            return;
        }
        const auto v = stats.value(key, 0ULL);
        if (v != 0) {
            line += ", " + key + " " + std::to_string(v);
        }
    });
    if (const auto e = stats.value("last_error", std::string{}); !e.empty()) {
        line += "; last error: " + e;
    }
    return line;
}

}  // namespace gyrocal::session
