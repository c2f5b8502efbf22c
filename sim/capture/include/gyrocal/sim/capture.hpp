#pragma once
// A capture: every wire exchange of one simulated device, as text a person can read and diff
// (docs/simulator.md "Record and replay"), after gpsd's test/daemon/*.log. A provenance header,
// then one line a read from the wire:
//
//   # gyrocal capture 1
//   # device: turntable
//   # protocol: modbus-tcp
//   # link: modbus_tcp
//   # endpoint: tcp 127.0.0.1:0
//   # date: 2026-01-05T10:00:00Z
//   # config: station.yaml
//   # config_sha256: 64 lowercase hex digits
//   # gyrocal: 0.3.0
//   # clock: scaled 200
//   #
//   + 0.000000 1
//   > 0.001210 1 000100000006010300000011
//   < 0.001342 1 0001000000250103220025…
//   - 0.918234 1 host
//
// `>` host to device, `<` device to host (bytes in hex, at most kMaxCaptureChunkBytes a line;
// a longer read is several lines in a row), `+` connection N opened, `-` closed by the host or
// the device. The time is the simulator's station time in seconds when the bytes were read.
// The header ends at the first line that is `#` alone; after it `#` lines are comments and
// blank lines are ignored.
//
// The parser is the trust boundary of `gyrocal-sim --replay`: it takes any bytes, refuses a
// file beyond the limits below, and reports every problem at file:line:column (InputError).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gyrocal::sim {

// Limits of a capture file. A record line is at most 50 bytes plus two hex digits a byte; a
// Modbus TCP exchange is about 150 bytes of capture, a CAN frame 60. The committed captures of
// tests/data/captures are far below all of them.
inline constexpr std::size_t kMaxCaptureFileBytes = std::size_t{16} << 20;  // 16 MiB
inline constexpr std::size_t kMaxCaptureLineBytes = 4096;   // a line, without its '\n'
inline constexpr std::size_t kMaxCaptureChunkBytes = 1024;  // bytes on one `>` or `<` line
inline constexpr int kMaxCaptureConnections = 1000;         // `+` lines of one capture
inline constexpr std::size_t kMaxCaptureDiagnostics = 20;   // errors listed before giving up
inline constexpr int kCaptureFormatVersion = 1;

enum class CaptureDirection {
    to_device,  // '>': bytes the host sent
    to_host,    // '<': bytes the device sent
    opened,     // '+': connection `connection` opened
    closed,     // '-': closed, by the host or by the device
};

struct CaptureRecord {
    CaptureDirection direction = CaptureDirection::to_device;
    std::int64_t t_ns = 0;  // station time
    int connection = 1;
    std::vector<std::uint8_t> bytes;  // `>` and `<`
    bool by_device = false;           // `-`: the device (server) closed, not the host
    int line = 0;                     // where it was read; 0 when made in memory
    int column = 0;                   // `>`, `<`: the column of the first hex digit
};

struct CaptureHeader {
    std::string device;    // turntable | gyro | environment
    std::string protocol;  // modbus-tcp | modbus-rtu | line | serial-gyro | can
    std::string link;  // the server: modbus_tcp | modbus_rtu | line | serial_gyro | can | env_rtu
    std::string endpoint;  // "tcp HOST:PORT" (as configured), "pty", "unix" or "socketpair"
    std::string date;      // UTC, YYYY-MM-DDTHH:MM:SSZ
    std::string config;    // the simulator's configuration file (its name)
    std::string config_sha256;
    std::string gyrocal;  // the release that recorded it
    std::string clock;    // "real", "virtual" or "scaled N"
};

struct Capture {
    std::string file;  // for diagnostics
    CaptureHeader header;
    std::vector<CaptureRecord> records;
};

// The device and protocol a link serves; false for a name that is not a link.
bool capture_link(std::string_view link, std::string* device, std::string* protocol);

// Throws InputError with every problem found (at most kMaxCaptureDiagnostics), each at
// file:line:column: the limits, the header (every key once, known values, link, protocol and
// device agreeing), each line's grammar, time never going back, connections opened in order
// and used only while open.
Capture parse_capture(std::string_view text, const std::string& file);
// Reads a regular file of at most kMaxCaptureFileBytes (reading no further) and parses it.
Capture read_capture(const std::filesystem::path& path);

// The header's lines, the closing `#` and a legend; and one record's line(s), '\n' ended,
// split at kMaxCaptureChunkBytes. What they write, parse_capture reads back unchanged.
std::string format_capture_header(const CaptureHeader& header);
std::string format_capture_record(const CaptureRecord& record);

// Lowercase hex of bytes, as on a `>` or `<` line.
std::string capture_hex(const std::uint8_t* bytes, std::size_t size);

}  // namespace gyrocal::sim
