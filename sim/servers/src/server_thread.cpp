#include "gyrocal/sim/server_thread.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <system_error>

namespace gyrocal::sim {

ServerThread::ServerThread() : stop_fd_(::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK)) {
    if (stop_fd_ < 0) {
        throw std::system_error(errno, std::generic_category(), "eventfd");
    }
}

ServerThread::~ServerThread() {
    // Derived classes must stop() in their destructors, before their members go; this is the
    // last line of defence.
    stop();
    ::close(stop_fd_);
}

bool ServerThread::pause_ms(int ms) const {
    pollfd p{stop_fd_, POLLIN, 0};
    return ::poll(&p, 1, ms) == 0 && !stopping_.load();
}

void ServerThread::start() {
    stopping_ = false;
    thread_ = std::thread([this] {
        while (!stopping_.load() && serve_once()) {
        }
    });
}

void ServerThread::stop() {
    stopping_ = true;
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(stop_fd_, &one, sizeof one);
    if (thread_.joinable()) {
        thread_.join();
    }
}

}  // namespace gyrocal::sim
