#include "gyrocal/drivers/serial/serial_link.hpp"

#include <fcntl.h>
#include <libserial/SerialPort.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <thread>

namespace gyrocal::drivers::serial {

namespace {

struct BaudEntry {
    std::int64_t baud;
    LibSerial::BaudRate rate;
};

constexpr std::array<BaudEntry, 9> kBauds = {{
    {1200, LibSerial::BaudRate::BAUD_1200},
    {2400, LibSerial::BaudRate::BAUD_2400},
    {4800, LibSerial::BaudRate::BAUD_4800},
    {9600, LibSerial::BaudRate::BAUD_9600},
    {19200, LibSerial::BaudRate::BAUD_19200},
    {38400, LibSerial::BaudRate::BAUD_38400},
    {57600, LibSerial::BaudRate::BAUD_57600},
    {115200, LibSerial::BaudRate::BAUD_115200},
    {230400, LibSerial::BaudRate::BAUD_230400},
}};

std::string line_name(ModemLine line) {
    return line == ModemLine::rts ? "RTS" : "DTR";
}

// libserial throws std::runtime_error(strerror(errno)) for a failed modem-line ioctl, so the
// errno itself is gone; ask the port again with TIOCMGET to learn why.
Error modem_error(int fd, const std::string& device, ModemLine line, const std::exception& e) {
    int bits = 0;
    const bool enotty = ::ioctl(fd, TIOCMGET, &bits) < 0 && errno == ENOTTY;
    if (enotty) {
        return make_error(Errc::not_supported,
                          device + ": cannot drive " + line_name(line) +
                              ": the port has no modem control lines (TIOCMGET/TIOCMBIS: " +
                              std::strerror(ENOTTY) +
                              "); a pseudo-terminal never has them, use a real UART");
    }
    return make_error(Errc::io, device + ": cannot drive " + line_name(line) + ": " + e.what());
}

// libserial 1.0 restores the port's old termios in Close() and throws when that fails, which
// it always does on a hung-up tty (EIO) — and its destructor calls Close() again, so the throw
// would terminate the program. Standing a scratch pty slave in for the dead descriptor lets
// Close() restore and close normally.
bool close_hung_up(LibSerial::SerialPort& port) {
    const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master < 0) {
        return false;
    }
    bool closed = false;
    std::array<char, 128> name{};
    if (::grantpt(master) == 0 && ::unlockpt(master) == 0 &&
        ::ptsname_r(master, name.data(), name.size()) == 0) {
        const int slave = ::open(name.data(), O_RDWR | O_NOCTTY | O_CLOEXEC);
        if (slave >= 0) {
            if (::dup2(slave, port.GetFileDescriptor()) >= 0) {
                try {
                    port.Close();
                    closed = true;
                } catch (const std::exception&) {
                    closed = false;
                }
            }
            ::close(slave);
        }
    }
    ::close(master);
    return closed;
}

}  // namespace

bool is_supported_baud(std::int64_t baud) {
    for (const auto& b : kBauds) {
        if (b.baud == baud) {
            return true;
        }
    }
    return false;
}

SerialLink::SerialLink() = default;

SerialLink::~SerialLink() {
    close();
}

bool SerialLink::is_open() const {
    return port_ && port_->IsOpen();
}

Result<int> SerialLink::reopen(std::chrono::milliseconds budget, const std::string& cause) {
    close();
    const auto start = std::chrono::steady_clock::now();
    auto wait = std::chrono::milliseconds{50};
    for (int attempt = 1;; ++attempt) {
        auto r = open(device_, baud_);
        if (r) {
            return attempt;
        }
        const auto spent = std::chrono::steady_clock::now() - start;
        if (spent + wait > budget) {
            return make_error(
                Errc::io,
                device_ + " " + cause + " and did not come back: " + r.error().message + " (" +
                    std::to_string(attempt) + " attempts over " +
                    std::to_string(
                        std::chrono::duration_cast<std::chrono::milliseconds>(spent).count()) +
                    " ms)");
        }
        std::this_thread::sleep_for(wait);
        wait = std::min(wait * 2, std::chrono::milliseconds{1000});
    }
}

Result<void> SerialLink::open(const std::string& device, std::int64_t baud) {
    close();
    device_ = device;
    baud_ = baud;
    LibSerial::BaudRate rate = LibSerial::BaudRate::BAUD_115200;
    bool known = false;
    for (const auto& b : kBauds) {
        if (b.baud == baud) {
            rate = b.rate;
            known = true;
        }
    }
    if (!known) {
        return make_error(Errc::not_supported,
                          device + ": unsupported baud rate " + std::to_string(baud));
    }
    auto port = std::make_unique<LibSerial::SerialPort>();
    try {
        port->Open(device);
        port->SetBaudRate(rate);
        port->SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
        port->SetParity(LibSerial::Parity::PARITY_NONE);
        port->SetStopBits(LibSerial::StopBits::STOP_BITS_1);
        port->SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
    } catch (const std::exception& e) {
        const bool opened = port->IsOpen();
        if (opened) {
            try {
                port->Close();
            } catch (const std::exception&) {
                if (!close_hung_up(*port)) {
                    (void)port.release();  // see close(): leaking beats terminating
                }
            }
        }
        return make_error(Errc::io, device + ": cannot open: " + e.what());
    }
    // Raw from the first byte: no echo, no line editing, no CR/LF translation. libserial's
    // defaults leave some of that to the driver, so make sure.
    const int fd = port->GetFileDescriptor();
    termios tio{};
    if (::tcgetattr(fd, &tio) == 0) {
        const speed_t speed = ::cfgetospeed(&tio);
        ::cfmakeraw(&tio);
        tio.c_cflag |= CLOCAL | CREAD;
        tio.c_cc[VMIN] = 0;
        tio.c_cc[VTIME] = 0;
        ::cfsetispeed(&tio, speed);
        ::cfsetospeed(&tio, speed);
        ::tcsetattr(fd, TCSANOW, &tio);
    }
    port_ = std::move(port);
    return {};
}

void SerialLink::close() noexcept {
    if (!port_) {
        return;
    }
    if (port_->IsOpen()) {
        try {
            port_->Close();
        } catch (const std::exception&) {
            if (!close_hung_up(*port_)) {
                // Nothing could close it: keep the descriptor rather than let libserial's
                // destructor throw and terminate the station.
                (void)port_.release();
            }
        }
    }
    port_.reset();
}

Error SerialLink::lost(const std::string& what) {
    close();
    return make_error(Errc::io, device_ + ": " + what);
}

Result<void> SerialLink::write(std::span<const std::uint8_t> bytes) {
    if (!is_open()) {
        return make_error(Errc::io, device_ + ": not open");
    }
    try {
        port_->Write(LibSerial::DataBuffer(bytes.begin(), bytes.end()));
    } catch (const std::exception& e) {
        return lost(std::string{"write failed: "} + e.what());
    }
    return {};
}

Result<void> SerialLink::write(const std::string& bytes) {
    return write(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                               bytes.size()));
}

Result<std::vector<std::uint8_t>> SerialLink::read_some(std::chrono::milliseconds wait) {
    if (!is_open()) {
        return make_error(Errc::io, device_ + ": not open");
    }
    const int fd = port_->GetFileDescriptor();
    std::vector<std::uint8_t> out;
    int timeout_ms = static_cast<int>(std::max<std::int64_t>(0, wait.count()));
    while (true) {
        pollfd p{fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, timeout_ms);
        if (ready < 0) {
            if (errno == EINTR) {
                continue;
            }
            return lost(std::string{"poll failed: "} + std::strerror(errno));
        }
        if (ready == 0) {
            return out;
        }
        std::array<std::uint8_t, 4096> buffer{};
        const ssize_t n = ::read(fd, buffer.data(), buffer.size());
        if (n > 0) {
            out.insert(out.end(), buffer.begin(), buffer.begin() + n);
            timeout_ms = 0;  // take what is already there, do not wait for more
            continue;
        }
        if (n == 0) {
            // poll said readable and read gave nothing: end of file, the other end hung up.
            return lost("end of file: the device hung up");
        }
        if (errno == EAGAIN || errno == EINTR) {
            return out;
        }
        return lost(std::string{"read failed: "} + std::strerror(errno));
    }
}

void SerialLink::discard_input() {
    if (is_open()) {
        ::tcflush(port_->GetFileDescriptor(), TCIFLUSH);
    }
}

Result<void> SerialLink::set_modem_line(ModemLine line, bool asserted) {
    if (!is_open()) {
        return make_error(Errc::io, device_ + ": not open");
    }
    try {
        if (line == ModemLine::rts) {
            port_->SetRTS(asserted);
        } else {
            port_->SetDTR(asserted);
        }
    } catch (const std::exception& e) {
        return modem_error(port_->GetFileDescriptor(), device_, line, e);
    }
    return {};
}

Result<bool> SerialLink::modem_line(ModemLine line) {
    if (!is_open()) {
        return make_error(Errc::io, device_ + ": not open");
    }
    try {
        return line == ModemLine::rts ? port_->GetRTS() : port_->GetDTR();
    } catch (const std::exception& e) {
        return modem_error(port_->GetFileDescriptor(), device_, line, e);
    }
}

}  // namespace gyrocal::drivers::serial
