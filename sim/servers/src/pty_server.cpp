#include "gyrocal/sim/pty_server.hpp"

#include <poll.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <thread>

namespace gyrocal::sim {

namespace {
// Bytes a line-noise burst is made of: control characters and symbols, never a whole frame.
constexpr std::string_view kGarbage = "\x07#~?\x15\xA5noise\x7F\r\n";
}  // namespace

PtyServer::PtyServer(LinkFaults& faults)
    : faults_(faults), pty_(std::make_unique<Pty>()), endpoint_(pty_->slave_path()) {}

PtyServer::~PtyServer() {
    stop();
}

bool PtyServer::write_all(std::span<const std::uint8_t> bytes) {
    if (!is_open()) {
        return false;
    }
    std::size_t done = 0;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
    while (done < bytes.size()) {
        const ssize_t n = ::write(pty_->master(), bytes.data() + done, bytes.size() - done);
        if (n > 0) {
            done += static_cast<std::size_t>(n);
        } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
            // The driver is not reading. A real UART would overrun: after a short wait the
            // rest is lost, as it would be on the wire.
            if (stopping() || std::chrono::steady_clock::now() > give_up) {
                return false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        } else {
            return false;
        }
    }
    return true;
}

void PtyServer::reply(std::span<const std::uint8_t> bytes) {
    if (faults_.silent.load() || LinkFaults::take(faults_.drop_replies)) {
        return;
    }
    if (const int delay = faults_.delay_ms.load(); delay > 0 && !pause_ms(delay)) {
        return;  // stopping
    }
    if (LinkFaults::take(faults_.close_next)) {
        pty_->hang_up();
        return;
    }
    if (LinkFaults::take(faults_.garbage_replies)) {
        write_all({reinterpret_cast<const std::uint8_t*>(kGarbage.data()), kGarbage.size()});
    }
    if (LinkFaults::take(faults_.corrupt_replies)) {
        std::string damaged(bytes.begin(), bytes.end());
        corrupt(damaged);
        write_all({reinterpret_cast<const std::uint8_t*>(damaged.data()), damaged.size()});
        return;
    }
    write_all(bytes);
}

bool PtyServer::serve_once() {
    std::array<pollfd, 2> fds{pollfd{stop_fd(), POLLIN, 0}, pollfd{-1, POLLIN, 0}};
    if (is_open()) {
        fds[1].fd = pty_->master();
    }
    const int timeout = tick_ms();
    if (::poll(fds.data(), fds.size(), timeout) < 0 && errno != EINTR) {
        return false;
    }
    if (fds[0].revents != 0) {
        return false;
    }
    if (fds[1].fd >= 0 && (fds[1].revents & POLLIN) != 0) {
        std::array<std::uint8_t, 4096> buffer{};
        const ssize_t n = ::read(pty_->master(), buffer.data(), buffer.size());
        if (n > 0) {
            received({buffer.data(), static_cast<std::size_t>(n)});
        }
    } else if (fds[1].fd >= 0 && (fds[1].revents & (POLLHUP | POLLERR)) != 0) {
        // No driver on the other end at the moment: do not spin.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    tick();
    return true;
}

}  // namespace gyrocal::sim
