#include "gyrocal/sim/can_gyro_server.hpp"

#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <system_error>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "wire_sample.hpp"

namespace gyrocal::sim {

namespace {

// Linux's values, spelled out so this file builds without <linux/can.h> (tests check them).
constexpr int kPfCan = 29;
constexpr int kCanRaw = 1;
constexpr std::uint32_t kCanErrBusOff = 0x00000040U;

struct SockaddrCan {
    sa_family_t can_family;
    int can_ifindex;
    std::uint8_t pad[16];
};

std::system_error sys_error(const std::string& what) {
    return std::system_error(errno, std::generic_category(), what);
}

}  // namespace

CanGyroServer::CanGyroServer(SimStation& station, LinkFaults& faults,
                             protocol::GyroCanLayout layout)
    : station_(station), faults_(faults), layout_(layout), port_(station.open_daq_port()) {}

CanGyroServer::~CanGyroServer() {
    stop();
    for (int fd : clients_) {
        ::close(fd);
    }
    if (listen_fd_ >= 0) {
        ::close(listen_fd_);
    }
    if (!unlink_path_.empty()) {
        ::unlink(unlink_path_.c_str());
    }
}

std::unique_ptr<CanGyroServer> CanGyroServer::socketpair(SimStation& station, LinkFaults& faults,
                                                         protocol::GyroCanLayout layout,
                                                         int* client_fd) {
    std::unique_ptr<CanGyroServer> s(new CanGyroServer(station, faults, layout));
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) != 0) {
        throw sys_error("socketpair");
    }
    s->clients_.push_back(fds[0]);
    *client_fd = fds[1];
    s->endpoint_ = "socketpair";
    return s;
}

std::unique_ptr<CanGyroServer> CanGyroServer::unix_socket(SimStation& station, LinkFaults& faults,
                                                          protocol::GyroCanLayout layout,
                                                          const std::string& path) {
    std::unique_ptr<CanGyroServer> s(new CanGyroServer(station, faults, layout));
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    if (path.size() >= sizeof addr.sun_path) {
        throw std::system_error(ENAMETOOLONG, std::generic_category(), path);
    }
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    s->listen_fd_ = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (s->listen_fd_ < 0) {
        throw sys_error("socket");
    }
    ::unlink(path.c_str());
    if (::bind(s->listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
        ::listen(s->listen_fd_, 4) != 0) {
        throw sys_error("bind " + path);
    }
    s->endpoint_ = path;
    s->unlink_path_ = path;
    return s;
}

std::unique_ptr<CanGyroServer> CanGyroServer::socketcan(SimStation& station, LinkFaults& faults,
                                                        protocol::GyroCanLayout layout,
                                                        const std::string& interface) {
    std::unique_ptr<CanGyroServer> s(new CanGyroServer(station, faults, layout));
    const int fd = ::socket(kPfCan, SOCK_RAW | SOCK_CLOEXEC, kCanRaw);
    if (fd < 0) {
        throw sys_error("CAN_RAW socket (this kernel has no AF_CAN? use the unix carrier)");
    }
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        ::close(fd);
        throw sys_error("CAN interface " + interface);
    }
    SockaddrCan addr{};
    addr.can_family = kPfCan;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        throw sys_error("bind CAN " + interface);
    }
    s->clients_.push_back(fd);
    s->endpoint_ = "socketcan:" + interface;
    return s;
}

void CanGyroServer::broadcast(const protocol::CanFrame& frame) {
    const auto wire = protocol::to_wire(frame);
    for (std::size_t i = 0; i < clients_.size();) {
        if (::send(clients_[i], wire.data(), wire.size(), MSG_NOSIGNAL | MSG_DONTWAIT) < 0 &&
            errno != EAGAIN) {
            ::close(clients_[i]);
            clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
            continue;
        }
        ++i;
    }
    ++sent_;
}

void CanGyroServer::handle(const protocol::CanFrame& frame) {
    if (faults_.silent.load()) {
        return;
    }
    if (const auto id = protocol::decode_sync(layout_, frame)) {
        station_.trigger(*id);
        return;
    }
    if (frame.id != layout_.command_id || frame.len < 1) {
        return;  // someone else's frame on the bus
    }
    const auto command = protocol::decode_command(layout_, frame);
    if (!command) {
        // A code this DAQ does not know answers 1, a known one of the wrong length 2.
        const bool known =
            frame.data[0] >= static_cast<std::uint8_t>(protocol::GyroCommand::zero) &&
            frame.data[0] <= static_cast<std::uint8_t>(protocol::GyroCommand::status);
        protocol::CanFrame reply;
        reply.id = layout_.reply_id;
        reply.len = 2;
        reply.data[0] = frame.data[0];
        reply.data[1] = known ? 2 : 1;
        if (!LinkFaults::take(faults_.drop_replies)) {
            broadcast(reply);
        }
        return;
    }
    std::uint8_t result = 0;
    switch (command.value().first) {
        case protocol::GyroCommand::zero:
            station_.daq_zero();
            break;
        case protocol::GyroCommand::stream_start:
            if (command.value().second == 0) {
                result = 2;
            } else {
                station_.daq_stream(port_, command.value().second);
            }
            break;
        case protocol::GyroCommand::stream_stop:
            station_.daq_stream(port_, 0.0);
            break;
        case protocol::GyroCommand::status:
            break;
    }
    if (!LinkFaults::take(faults_.drop_replies)) {
        broadcast(protocol::encode_reply(layout_, command.value().first, result));
    }
}

void CanGyroServer::pump() {
    while (LinkFaults::take(faults_.error_frames)) {
        protocol::CanFrame err;
        err.id = protocol::kCanErrFlag | kCanErrBusOff;
        err.len = 8;
        broadcast(err);
    }
    if (faults_.silent.load()) {
        (void)station_.daq_drain(port_);
        return;
    }
    for (const GyroSample& s : station_.daq_drain(port_)) {
        if (LinkFaults::take(faults_.lose_frames)) {
            ++lost_;
            continue;
        }
        const auto wire = to_wire_sample<protocol::GyroSampleWire>(s);
        const auto frames = protocol::encode_sample(layout_, wire);
        if (frames) {
            broadcast(frames.value().first);
            broadcast(frames.value().second);
        }
    }
    const double now = station_.now_s();
    if (now >= next_heartbeat_s_) {
        broadcast(protocol::encode_heartbeat(layout_, station_.daq_status()));
        next_heartbeat_s_ = std::floor(now) + 1.0;
    }
}

bool CanGyroServer::serve_once() {
    std::vector<pollfd> fds{{stop_fd(), POLLIN, 0}};
    if (listen_fd_ >= 0) {
        fds.push_back({listen_fd_, POLLIN, 0});
    }
    for (int fd : clients_) {
        fds.push_back({fd, POLLIN, 0});
    }
    if (::poll(fds.data(), fds.size(), 2) < 0 && errno != EINTR) {
        return false;
    }
    if (fds[0].revents != 0) {
        return false;
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
        if (fds[i].revents == 0) {
            continue;
        }
        if (fds[i].fd == listen_fd_) {
            const int c = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
            if (c >= 0) {
                clients_.push_back(c);
            }
            continue;
        }
        std::array<std::uint8_t, 64> buf{};
        const ssize_t n = ::recv(fds[i].fd, buf.data(), buf.size(), MSG_DONTWAIT);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
            ::close(fds[i].fd);
            std::erase(clients_, fds[i].fd);
            continue;
        }
        if (n > 0) {
            const auto frame = protocol::from_wire({buf.data(), static_cast<std::size_t>(n)});
            if (frame) {
                handle(frame.value());
            }
        }
    }
    pump();
    return true;
}

}  // namespace gyrocal::sim
