#include "gyrocal/drivers/can/can_carrier.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>

namespace gyrocal::drivers {

namespace {

Error sys_error(const std::string& what) {
    return make_error(Errc::io, what + ": " + std::strerror(errno));
}

}  // namespace

// ---------------------------------------------------------------- SocketCarrier

SocketCarrier::SocketCarrier(int fd, std::string description)
    : fd_(fd), description_(std::move(description)) {
    const int on = 1;
    // Best effort: without it, frames carry no kernel time and the driver stamps them itself.
    (void)::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
}

SocketCarrier::~SocketCarrier() {
    ::close(fd_);
}

Result<void> SocketCarrier::send(const protocol::CanFrame& frame) {
    const auto wire = protocol::to_wire(frame);
    for (;;) {
        const ssize_t n = ::send(fd_, wire.data(), wire.size(), MSG_NOSIGNAL);
        if (n == static_cast<ssize_t>(wire.size())) {
            return {};
        }
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) {
            return sys_error(description_ + ": send");
        }
        return make_error(Errc::io, description_ + ": short send");
    }
}

Result<std::optional<ReceivedFrame>> SocketCarrier::receive(std::chrono::milliseconds wait) {
    // Room for a CAN FD frame (72 bytes), so one is recognised and refused, not truncated.
    std::array<std::uint8_t, 80> buf{};
    alignas(cmsghdr) std::array<char, CMSG_SPACE(sizeof(timespec))> control{};
    bool waited = false;
    for (;;) {
        iovec iov{buf.data(), buf.size()};
        msghdr msg{};
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control.data();
        msg.msg_controllen = control.size();
        const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
            if (waited || wait.count() <= 0) {
                return std::optional<ReceivedFrame>{};
            }
            pollfd p{fd_, POLLIN, 0};
            const int r = ::poll(&p, 1, static_cast<int>(wait.count()));
            if (r < 0 && errno != EINTR) {
                return sys_error(description_ + ": poll");
            }
            if (r > 0 && (p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR)) != 0) {
                return make_error(Errc::io, description_ + ": the link was closed");
            }
            waited = true;
            continue;
        }
        if (n < 0) {
            return sys_error(description_ + ": recvmsg");
        }
        if (n == 0) {
            return make_error(Errc::io, description_ + ": the link was closed by the other end");
        }
        if ((msg.msg_flags & MSG_TRUNC) != 0 ||
            n != static_cast<ssize_t>(protocol::kCanFrameSize)) {
            return make_error(Errc::protocol, description_ + ": a " + std::to_string(n) +
                                                  "-byte datagram is not a classical can_frame");
        }
        auto frame = protocol::from_wire({buf.data(), protocol::kCanFrameSize});
        if (!frame) {
            return frame.error();
        }
        ReceivedFrame received{frame.value(), std::nullopt};
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
            if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
                timespec ts{};
                std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
                received.kernel_time =
                    std::chrono::seconds{ts.tv_sec} + std::chrono::nanoseconds{ts.tv_nsec};
            }
        }
        return std::optional<ReceivedFrame>{received};
    }
}

// ---------------------------------------------------------------- SeqpacketCarrier

Result<std::unique_ptr<CanCarrier>> SeqpacketCarrier::connect(const std::filesystem::path& path) {
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    const std::string p = path.string();
    if (p.size() >= sizeof addr.sun_path) {
        return make_error(Errc::io, "unix carrier path too long: " + p);
    }
    std::memcpy(addr.sun_path, p.c_str(), p.size() + 1);
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd < 0) {
        return sys_error("unix carrier socket");
    }
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        const Error e = sys_error("unix carrier: connect " + p);
        ::close(fd);
        return e;
    }
    return std::unique_ptr<CanCarrier>(new SeqpacketCarrier(fd, "unix:" + p));
}

Result<std::unique_ptr<CanCarrier>> SeqpacketCarrier::adopt(int fd) {
    int type = 0;
    socklen_t len = sizeof type;
    if (fd < 0 || ::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0) {
        return sys_error("unix carrier: descriptor " + std::to_string(fd));
    }
    if (type != SOCK_SEQPACKET) {
        ::close(fd);
        return make_error(Errc::io, "unix carrier: descriptor " + std::to_string(fd) +
                                        " is not a SOCK_SEQPACKET socket");
    }
    return std::unique_ptr<CanCarrier>(new SeqpacketCarrier(fd, "fd:" + std::to_string(fd)));
}

// ---------------------------------------------------------------- SocketCanCarrier

Result<std::unique_ptr<CanCarrier>> SocketCanCarrier::open(
    const std::string& interface, const std::vector<std::uint32_t>& receive_ids,
    bool error_frames) {
    const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return sys_error("CAN_RAW socket (this kernel has no AF_CAN? use the unix carrier)");
    }
    const auto fail_with = [fd](const std::string& what) {
        const Error e = sys_error(what);
        ::close(fd);
        return e;
    };
    // Only our ids, exactly: standard frames, not remote requests.
    std::vector<can_filter> filters;
    for (const std::uint32_t id : receive_ids) {
        filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
    }
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.empty() ? nullptr : filters.data(),
                     static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
        return fail_with("CAN_RAW_FILTER");
    }
    const can_err_mask_t err_mask = error_frames ? CAN_ERR_MASK : 0U;
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) != 0) {
        return fail_with("CAN_RAW_ERR_FILTER");
    }
    // A stream at a few hundred hertz must survive a caller that reads only now and then.
    const int rcvbuf = 1 << 20;
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        return fail_with("CAN interface " + interface);
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
        return fail_with("bind CAN " + interface);
    }
    return std::unique_ptr<CanCarrier>(new SocketCanCarrier(fd, "socketcan:" + interface));
}

// ---------------------------------------------------------------- parameters and factories

CarrierOptions read_carrier_options(YamlMapReader& reader,
                                    const std::filesystem::path& config_dir) {
    CarrierOptions o;
    if (auto v = reader.word("carrier", {"socketcan", "unix"})) {
        o.carrier = *v;
    }
    if (auto v = reader.string("interface")) {
        if (v->empty() || v->size() >= IFNAMSIZ) {
            reader.error("interface", "a network interface name of 1 to 15 characters");
        } else {
            o.interface = *v;
        }
    }
    if (auto v = reader.string("path")) {
        const std::filesystem::path p{*v};
        o.path = p.is_relative() ? config_dir / p : p;
    }
    if (o.carrier == "unix" && o.path.empty()) {
        reader.error("path", "the unix carrier needs a path (the CAN socket gyrocal-sim prints)");
    }
    return o;
}

protocol::GyroCanLayout read_can_layout(YamlMapReader& reader,
                                        const std::filesystem::path& config_dir,
                                        DiagnosticSink& sink) {
    const auto v = reader.string("layout");
    if (!v) {
        return protocol::GyroCanLayout{};
    }
    const std::filesystem::path p{*v};
    try {
        return protocol::load_gyro_can_layout(p.is_relative() ? config_dir / p : p);
    } catch (const InputError& e) {
        for (const auto& d : e.diagnostics()) {
            sink.add(d.where, d.field, d.message);
        }
        reader.error("layout", "the CAN layout " + *v + " is not usable (see above)");
    }
    return protocol::GyroCanLayout{};
}

CarrierFactory make_carrier_factory(const CarrierOptions& options,
                                    std::vector<std::uint32_t> receive_ids, bool error_frames) {
    if (options.carrier == "unix") {
        return [path = options.path] { return SeqpacketCarrier::connect(path); };
    }
    return [interface = options.interface, ids = std::move(receive_ids), error_frames] {
        return SocketCanCarrier::open(interface, ids, error_frames);
    };
}

CarrierFactory socketpair_carrier_factory(int fd) {
    return [fd]() -> Result<std::unique_ptr<CanCarrier>> {
        const int copy = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
        if (copy < 0) {
            return sys_error("unix carrier: dup descriptor " + std::to_string(fd));
        }
        return SeqpacketCarrier::adopt(copy);
    };
}

}  // namespace gyrocal::drivers
