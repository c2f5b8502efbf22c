#pragma once
// One serial port (a UART, a USB adapter or a pseudo-terminal) opened raw, 8N1, no flow control,
// shared by the serial drivers. libserial opens, configures, writes and drives the modem lines;
// reads go through the port's descriptor with poll(2), because libserial 1.0's Read cannot tell
// end of file from "no data yet" (it retries a 0-byte read until its timeout), and a read that
// returns 0 bytes on end of file is a lost device, not data (STYLE, satpulse #172).
//
// Lifecycle: closed ──open()──▶ open ──close() or end of file/read error──▶ closed.
// Threading: one thread (the owning driver's caller) uses a link.

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gyrocal/api/result.hpp"

namespace LibSerial {
class SerialPort;
}

namespace gyrocal::drivers::serial {

enum class ModemLine { rts, dtr };

// The baud rates libserial (and termios) can set: 1200 … 230400 in the usual steps.
bool is_supported_baud(std::int64_t baud);

class SerialLink {
  public:
    SerialLink();
    SerialLink(const SerialLink&) = delete;
    SerialLink& operator=(const SerialLink&) = delete;
    ~SerialLink();

    // Opens `device` raw at `baud` (is_supported_baud). Errc::io naming the device and the
    // reason when it cannot be opened or configured. Closes any port open before.
    Result<void> open(const std::string& device, std::int64_t baud);
    void close() noexcept;
    bool is_open() const;
    // After a hang-up (a USB adapter unplugged and plugged back in reappears at the same
    // path): opens the device last opened again, trying at 50 ms, then doubling up to 1 s
    // between attempts, on the steady clock (the device comes back in real time), until
    // `budget` has passed. Returns the attempts it took, or the last failure naming how long
    // it tried. A budget of 0 tries once. Closes the port first; `cause` says what happened
    // ("hung up (end of file)"), for the error: "<device> <cause> and did not come back: …".
    Result<int> reopen(std::chrono::milliseconds budget, const std::string& cause);
    const std::string& device() const { return device_; }

    Result<void> write(std::span<const std::uint8_t> bytes);
    Result<void> write(const std::string& bytes);

    // Waits up to `wait` (real time: the serial read timeout) for the first byte, then takes
    // every byte already there. An empty result is a timeout. End of file (the other end hung
    // up) or a read error is Errc::io and closes the link.
    Result<std::vector<std::uint8_t>> read_some(std::chrono::milliseconds wait);
    // Drops whatever input is waiting (stale replies of an earlier, timed-out request).
    void discard_input();

    // Asserts or releases a modem control line. Errc::not_supported when the port has no modem
    // lines (ENOTTY: a pseudo-terminal, some USB adapters), Errc::io for other failures.
    Result<void> set_modem_line(ModemLine line, bool asserted);
    Result<bool> modem_line(ModemLine line);

  private:
    Error lost(const std::string& what);

    std::unique_ptr<LibSerial::SerialPort> port_;
    std::string device_;
    std::int64_t baud_ = 115200;
};

}  // namespace gyrocal::drivers::serial
