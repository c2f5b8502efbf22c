#pragma once
// Raw descriptors for tests that play the client by hand: a pty opened in raw mode, reads
// with a deadline. Independent of the project's drivers and codecs.

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace gyrocal::test {

class RawFd {
  public:
    explicit RawFd(int fd = -1) : fd_(fd) {}
    RawFd(const RawFd&) = delete;
    RawFd& operator=(const RawFd&) = delete;
    RawFd(RawFd&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
    RawFd& operator=(RawFd&& o) noexcept {
        if (this != &o) {
            if (fd_ >= 0) {
                ::close(fd_);
            }
            fd_ = o.fd_;
            o.fd_ = -1;
        }
        return *this;
    }
    ~RawFd() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }
    int get() const { return fd_; }

    // Opens a pty slave (or any tty) raw, as a serial driver would.
    static RawFd open_tty(const std::string& path) {
        const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
        if (fd >= 0) {
            termios tio{};
            ::tcgetattr(fd, &tio);
            ::cfmakeraw(&tio);
            ::tcsetattr(fd, TCSANOW, &tio);
        }
        return RawFd(fd);
    }

    bool write_all(const void* data, std::size_t n) const {
        return ::write(fd_, data, n) == static_cast<ssize_t>(n);
    }
    bool write_all(const std::string& s) const { return write_all(s.data(), s.size()); }
    bool write_all(const std::vector<std::uint8_t>& b) const {
        return write_all(b.data(), b.size());
    }

    // Reads whatever arrives within `ms`; stops early once `until` bytes are in (0: wait it out).
    std::vector<std::uint8_t> read_for(int ms, std::size_t until = 0) const {
        std::vector<std::uint8_t> out;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
        while (until == 0 || out.size() < until) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - std::chrono::steady_clock::now());
            if (left.count() <= 0) {
                break;
            }
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
                break;
            }
            std::uint8_t buf[512];
            const ssize_t n = ::read(fd_, buf, sizeof buf);
            if (n <= 0) {
                break;
            }
            out.insert(out.end(), buf, buf + n);
        }
        return out;
    }
    // Reads up to and including the first '\n', within `ms`.
    std::string read_line(int ms) const {
        std::string line;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
        while (line.empty() || line.back() != '\n') {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                deadline - std::chrono::steady_clock::now());
            pollfd p{fd_, POLLIN, 0};
            if (left.count() <= 0 || ::poll(&p, 1, static_cast<int>(left.count())) <= 0) {
                break;
            }
            char c = 0;
            if (::read(fd_, &c, 1) != 1) {
                break;
            }
            line.push_back(c);
        }
        return line;
    }

  private:
    int fd_;
};

}  // namespace gyrocal::test
