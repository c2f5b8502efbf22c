#pragma once
// The byte stream a protocol-file driver speaks over: a serial line (libserial, through the
// serial drivers' SerialLink) or a TCP connection (Boost.Asio). Both read with a real-time
// wait, since the controller answers in real time whatever the station clock does.
//
// Lifecycle: closed ──open()──▶ open ──close(), end of file or a read error──▶ closed.
// Threading: one thread (the owning driver's caller).

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/result.hpp"

namespace gyrocal::drivers::stream {

class StreamLink {
  public:
    virtual ~StreamLink() = default;
    virtual Result<void> open() = 0;
    virtual void close() noexcept = 0;
    virtual bool is_open() const = 0;
    // Opens again after a hang-up, trying with a doubling back-off (50 ms up to 1 s) until
    // `budget` has passed; `cause` is said in the error ("hung up (end of file)").
    virtual Result<int> reopen(std::chrono::milliseconds budget, const std::string& cause) = 0;
    virtual Result<void> write(const std::string& bytes) = 0;
    // Waits up to `wait` for the first byte, then takes what is there; empty on a timeout.
    // End of file or a read error is Errc::io and closes the link.
    virtual Result<std::vector<std::uint8_t>> read_some(std::chrono::milliseconds wait) = 0;
    virtual void discard_input() = 0;
    // "/dev/ttyUSB0" or "192.168.0.10:50000".
    virtual std::string endpoint() const = 0;
};

std::unique_ptr<StreamLink> make_serial_link(std::string device, std::int64_t baud);
std::unique_ptr<StreamLink> make_tcp_link(std::string host, std::string port);

}  // namespace gyrocal::drivers::stream
