#pragma once
// The simulator's links: one row per protocol server a simulated station runs. The closed
// list every part of the simulator reads (issue 29 item 2): the `sim.servers` and `sim.faults`
// keys of a station file (sim/config), the servers SimServers starts and their link faults
// (sim/servers), the endpoints line gyrocal-sim prints (sim/app), and the capture header's
// link, device, protocol and endpoint (sim/capture). A new link is a new row here, then the
// code that makes its server.

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace gyrocal::sim {

// In the order of the endpoints line.
enum class Link : std::size_t { modbus_tcp, modbus_rtu, line, serial_gyro, env_rtu, can };
inline constexpr std::size_t kLinkCount = 6;

// What a link's endpoint is, in the endpoints line and in a capture header:
//   tcp   "HOST:PORT" (capture: "tcp HOST:PORT"), any number of connections;
//   pty   the path of a pseudo-terminal, one connection;
//   can   a CAN carrier: "socketpair", a unix socket's path (capture: "unix") or
//         "socketcan:IF".
enum class EndpointKind { tcp, pty, can };

// The server class behind a link (sim/servers).
enum class ServerKind { modbus_tcp, modbus_rtu, line_turntable, serial_gyro, can_gyro };

struct LinkInfo {
    Link link;
    std::string_view name;      // the key in sim.servers / sim.faults, the capture's link
    std::string_view device;    // the capture's device: turntable | gyro | environment
    std::string_view protocol;  // the capture's protocol
    EndpointKind endpoint;
    ServerKind server;
    bool recordable;  // gyrocal-sim --record can stand a tap in front of it (docs/simulator.md "Record
                      // and replay": TCP and the unix CAN carrier; a pty has one end)
};

inline constexpr std::array<LinkInfo, kLinkCount> kLinks = {{
    {Link::modbus_tcp, "modbus_tcp", "turntable", "modbus-tcp", EndpointKind::tcp,
     ServerKind::modbus_tcp, true},
    {Link::modbus_rtu, "modbus_rtu", "turntable", "modbus-rtu", EndpointKind::pty,
     ServerKind::modbus_rtu, false},
    {Link::line, "line", "turntable", "line", EndpointKind::pty, ServerKind::line_turntable, false},
    {Link::serial_gyro, "serial_gyro", "gyro", "serial-gyro", EndpointKind::pty,
     ServerKind::serial_gyro, false},
    {Link::env_rtu, "env_rtu", "environment", "modbus-rtu", EndpointKind::pty,
     ServerKind::modbus_rtu, false},
    {Link::can, "can", "gyro", "can", EndpointKind::can, ServerKind::can_gyro, true},
}};

constexpr std::size_t index_of(Link link) {
    return static_cast<std::size_t>(link);
}

constexpr const LinkInfo& link_info(Link link) {
    return kLinks[index_of(link)];
}

constexpr std::string_view link_name(Link link) {
    return link_info(link).name;
}

// The row named `name`; nullptr when no link has that name.
constexpr const LinkInfo* find_link(std::string_view name) {
    for (const LinkInfo& l : kLinks) {
        if (l.name == name) {
            return &l;
        }
    }
    return nullptr;
}

// "modbus_tcp, modbus_rtu, …, can": the names for a message that lists the choices.
inline std::string link_names() {
    std::string out;
    for (const LinkInfo& l : kLinks) {
        out += (out.empty() ? "" : ", ") + std::string{l.name};
    }
    return out;
}

// One value per link, indexed by Link: the servers' faults, the endpoints, what is enabled.
template <typename T>
struct PerLink {
    std::array<T, kLinkCount> values{};

    T& operator[](Link link) { return values[index_of(link)]; }
    const T& operator[](Link link) const { return values[index_of(link)]; }
    // nullptr when no link is named `name`.
    T* find(std::string_view name) {
        const LinkInfo* l = find_link(name);
        return l == nullptr ? nullptr : &values[index_of(l->link)];
    }
};

// Every link's value `v`: `PerLink<bool> enabled = per_link(true)`.
template <typename T>
constexpr PerLink<T> per_link(const T& v) {
    PerLink<T> p;
    p.values.fill(v);
    return p;
}

// The table's invariants, checked where it is compiled: rows in enum order, names unique.
consteval bool links_well_formed() {
    for (std::size_t i = 0; i < kLinkCount; ++i) {
        if (index_of(kLinks[i].link) != i) {
            return false;
        }
        for (std::size_t j = i + 1; j < kLinkCount; ++j) {
            if (kLinks[i].name == kLinks[j].name) {
                return false;
            }
        }
    }
    return true;
}
static_assert(links_well_formed(), "kLinks: one row per Link, in enum order, unique names");

}  // namespace gyrocal::sim
