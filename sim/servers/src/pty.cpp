#include "gyrocal/sim/pty.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <system_error>

namespace gyrocal::sim {

Pty::Pty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
        const int e = errno;
        hang_up();
        throw std::system_error(e, std::generic_category(), "posix_openpt");
    }
    char name[128];
    if (::ptsname_r(master_, name, sizeof name) != 0) {
        const int e = errno;
        hang_up();
        throw std::system_error(e, std::generic_category(), "ptsname_r");
    }
    slave_path_ = name;
    slave_keepalive_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_keepalive_ < 0) {
        const int e = errno;
        hang_up();
        throw std::system_error(e, std::generic_category(), "open " + slave_path_);
    }
    // Raw from the start: no echo of the simulator's replies back to itself, no CR/LF
    // translation, every byte as it is — as a real UART.
    termios tio{};
    if (::tcgetattr(slave_keepalive_, &tio) == 0) {
        ::cfmakeraw(&tio);
        ::tcsetattr(slave_keepalive_, TCSANOW, &tio);
    }
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
}

Pty::~Pty() {
    hang_up();
}

void Pty::hang_up() {
    if (slave_keepalive_ >= 0) {
        ::close(slave_keepalive_);
        slave_keepalive_ = -1;
    }
    if (master_ >= 0) {
        ::close(master_);
        master_ = -1;
    }
}

}  // namespace gyrocal::sim
