#include "gyrocal/cli/client_connection.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace gyrocal::cli {

namespace {

using control::Json;

std::string errno_text(int error) {
    return std::strerror(error);
}

// The message for a socket that cannot be reached: what failed and what to check.
Error unreachable(const std::string& path, int error) {
    std::string message = "cannot reach gyrocald at " + path + ": " + errno_text(error) +
                          "\n  is the daemon running? check `systemctl status gyrocald`";
    if (error == EACCES || error == EPERM) {
        message +=
            "\n  permission denied: the socket is for members of group gyrocal; check `id -nG` "
            "(add yourself with `sudo usermod -aG gyrocal $USER`, then log in again)";
    }
    return make_error(Errc::io, std::move(message));
}

int remaining_ms(std::chrono::steady_clock::time_point deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    return static_cast<int>(std::clamp<long long>(left.count(), 0, 24LL * 3600 * 1000));
}

// Waits for `events` on fd until the deadline: 1 ready, 0 timed out, -1 error (errno set).
int wait_for(int fd, short events, std::chrono::steady_clock::time_point deadline) {
    for (;;) {
        pollfd p{fd, events, 0};
        const int n = ::poll(&p, 1, remaining_ms(deadline));
        if (n < 0 && errno == EINTR) {
            continue;
        }
        return n;
    }
}

bool is_reply(const Json& line) {
    return line.is_object() && line.contains("ok") && !line.contains("class");
}

bool is_event(const Json& line) {
    if (!line.is_object()) {
        return false;
    }
    const auto cls = line.find("class");
    return cls != line.end() && cls->is_string() && cls->get<std::string>() == "EVENT";
}

}  // namespace

Result<std::unique_ptr<ClientConnection>> ClientConnection::open(const ConnectOptions& options) {
    const auto deadline = Clock::now() + options.connect_timeout;
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    if (options.socket_path.empty() || options.socket_path.size() >= sizeof address.sun_path) {
        return make_error(Errc::io, "socket path '" + options.socket_path +
                                        "' is empty or longer than " +
                                        std::to_string(sizeof address.sun_path - 1) + " bytes");
    }
    std::copy(options.socket_path.begin(), options.socket_path.end(), address.sun_path);

    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) {
        return make_error(Errc::io, "socket: " + errno_text(errno));
    }
    // Owned from here: the destructor closes it on every path below.
    auto connection = std::make_unique<ClientConnection>(Passkey{}, fd, options);

    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
        if (errno != EINPROGRESS && errno != EAGAIN) {
            return unreachable(options.socket_path, errno);
        }
        // A full backlog: wait for the daemon to accept, within the timeout.
        const int ready = wait_for(fd, POLLOUT, deadline);
        if (ready <= 0) {
            return make_error(Errc::timeout, "gyrocald at " + options.socket_path +
                                                 " did not accept the connection in time");
        }
        int error = 0;
        socklen_t length = sizeof error;
        ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length);
        if (error != 0) {
            return unreachable(options.socket_path, error);
        }
    }

    auto banner = connection->read_line(deadline);
    if (!banner) {
        return make_error(banner.error().code, "no version banner from gyrocald at " +
                                                   options.socket_path + ": " +
                                                   banner.error().message);
    }
    auto version = control::parse_banner(banner.value());
    if (!version) {
        return make_error(Errc::protocol, "gyrocald at " + options.socket_path +
                                              " sent a bad banner: " + version.error().message);
    }
    if (!control::compatible(version.value())) {
        const auto& v = version.value();
        return make_error(Errc::protocol,
                          "gyrocald at " + options.socket_path + " (release " + v.release +
                              ") speaks control protocol " + std::to_string(v.proto_major) + "." +
                              std::to_string(v.proto_minor) + "; this gyrocal speaks " +
                              std::to_string(control::kProtoMajor) + "." +
                              std::to_string(control::kProtoMinor) +
                              ": refusing to talk to it (install matching versions)");
    }
    connection->version_ = version.value();
    return connection;
}

ClientConnection::ClientConnection(Passkey /*unused*/, int fd, ConnectOptions options)
    : fd_(fd), options_(std::move(options)), assembler_(kMaxLineBytes) {}

ClientConnection::~ClientConnection() {
    ::close(fd_);
}

Result<control::Json> ClientConnection::request(const control::Command& command,
                                                std::vector<control::Json>* events) {
    const auto deadline = Clock::now() + options_.read_timeout;
    const Json id = next_id_++;
    if (auto sent = write_all(control::encode_request(control::Request{id, command}), deadline);
        !sent) {
        return sent.error();
    }
    for (;;) {
        auto line = read_line(deadline);
        if (!line) {
            if (line.error().code == Errc::timeout) {
                return make_error(Errc::timeout,
                                  "no reply from gyrocald to '" +
                                      std::string{control::to_string(control::verb_of(command))} +
                                      "' within " + std::to_string(options_.read_timeout.count()) +
                                      " ms");
            }
            return line.error();
        }
        Json message = Json::parse(line.value(), nullptr, /*allow_exceptions=*/false);
        if (is_event(message)) {
            if (events != nullptr) {
                events->push_back(std::move(message));
            }
            continue;
        }
        if (!is_reply(message)) {
            return make_error(Errc::protocol,
                              "gyrocald sent a line that is neither a reply nor an event: " +
                                  line.value().substr(0, 200));
        }
        // A null id answers a request the daemon could not read; ours is the only one pending.
        const auto reply_id = message.find("id");
        if (reply_id == message.end() || *reply_id == id || reply_id->is_null()) {
            return message;
        }
    }
}

Result<control::Json> ClientConnection::next_event(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        auto line = read_line(deadline);
        if (!line) {
            return line.error();
        }
        Json message = Json::parse(line.value(), nullptr, /*allow_exceptions=*/false);
        if (is_event(message)) {
            return message;
        }
        if (!is_reply(message)) {
            return make_error(Errc::protocol,
                              "gyrocald sent a line that is neither a reply nor an event: " +
                                  line.value().substr(0, 200));
        }
    }
}

Result<std::string> ClientConnection::read_line(Clock::time_point deadline) {
    for (;;) {
        if (!lines_.empty()) {
            std::string line = std::move(lines_.front());
            lines_.erase(lines_.begin());
            return line;
        }
        const int ready = wait_for(fd_, POLLIN, deadline);
        if (ready < 0) {
            return make_error(Errc::io, "poll: " + errno_text(errno));
        }
        if (ready == 0) {
            return make_error(Errc::timeout, "timed out waiting for gyrocald");
        }
        char buffer[4096];
        const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) {
                continue;
            }
            return make_error(Errc::io, "read: " + errno_text(errno));
        }
        if (n == 0) {
            return make_error(Errc::io, "gyrocald closed the connection");
        }
        for (auto& frame : assembler_.feed(std::string_view{buffer, static_cast<std::size_t>(n)})) {
            if (std::holds_alternative<control::OversizedLine>(frame)) {
                return make_error(Errc::protocol, "gyrocald sent a line longer than " +
                                                      std::to_string(assembler_.limit()) +
                                                      " bytes");
            }
            lines_.push_back(std::move(std::get<std::string>(frame)));
        }
    }
}

Result<void> ClientConnection::write_all(const std::string& bytes, Clock::time_point deadline) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
        if (n >= 0) {
            done += static_cast<std::size_t>(n);
            continue;
        }
        if (errno == EINTR) {
            continue;
        }
        if (errno != EAGAIN && errno != EWOULDBLOCK) {
            return make_error(Errc::io, "write to gyrocald: " + errno_text(errno));
        }
        if (wait_for(fd_, POLLOUT, deadline) <= 0) {
            return make_error(Errc::timeout, "timed out writing to gyrocald");
        }
    }
    return {};
}

}  // namespace gyrocal::cli
