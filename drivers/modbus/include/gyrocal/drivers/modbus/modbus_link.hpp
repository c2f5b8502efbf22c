#pragma once
// One Modbus client link (libmodbus, TCP or RTU) with the robustness a station needs (issue 4):
// a response timeout on every request; on the first timeout (or a broken connection) the link
// is closed and reopened at once, and the request is sent again on the new link. A further
// link failure before any success closes it for a backoff (initial, doubling, capped) on the
// station clock: requests made meanwhile fail at once with Errc::io instead of each timing out
// in turn (EPICS modbus #6), and the first request after it reopens the link. CRC errors, malformed
// replies and transient exception replies (busy, acknowledge, server failure, gateway) are retried
// up to `retries` times on the same link. Every failure is logged to the owner's logger (the
// host's: HostContext::logger, which rate-limits repeats), naming the endpoint: one the link
// retries as a warning, one it returns at debug level only, since its caller reports it. Every
// request, error, timeout, retry, reconnect and latency is counted through the owner's
// statistics.
//
// Lifecycle: closed ──open()──▶ open; a timeout or broken connection closes it, the next
// request reopens it. Threading: one thread (the device's caller) uses a link.
//
// A retried write sends the same registers again: the turntable's command block carries its
// cmd_seq, so a controller that already executed it does not execute it twice.

#include <spdlog/fwd.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/result.hpp"

struct _modbus;

namespace gyrocal::drivers::modbus {

enum class Transport { tcp, rtu };

struct LinkConfig {
    Transport transport = Transport::tcp;
    std::string host = "127.0.0.1";  // tcp
    int port = 502;                  // tcp
    std::string device;              // rtu: the serial device path
    int baud = 19200;                // rtu
    char parity = 'N';               // rtu: N, E or O
    int data_bits = 8;               // rtu
    int stop_bits = 1;               // rtu
    int unit_id = 1;
    int response_timeout_ms = 500;
    int retries = 3;                 // further attempts after a CRC/data/exception error
    int reconnect_backoff_ms = 100;  // wait after the first failed reopen, then doubling
    int reconnect_backoff_max_ms = 5000;

    // "tcp 127.0.0.1:502 unit 1" or "rtu /dev/ttyUSB0 19200 8N1 unit 1", for messages.
    std::string describe() const;
};

class ModbusLink {
  public:
    // Applies f to the owner's statistics (under the owner's lock).
    using StatsUpdate = std::function<void(const std::function<void(DeviceStats&)>&)>;

    // `log`: where failures are reported (null: nowhere).
    ModbusLink(LinkConfig config, Clock& clock, std::string name, StatsUpdate stats,
               std::shared_ptr<spdlog::logger> log);
    ModbusLink(const ModbusLink&) = delete;
    ModbusLink& operator=(const ModbusLink&) = delete;
    ~ModbusLink();

    // Opens the link now (a connect at start-up): Errc::io naming the endpoint when it fails.
    Result<void> open();
    void close();
    // Lifts the backoff, so the next request reopens at once (an emergency stop must not wait).
    void reopen_now() { next_open_at_ = clock_.now(); }
    bool is_open() const { return ctx_ != nullptr; }

    // Reads `out.size()` holding registers from `address`.
    Result<void> read(int address, std::span<std::uint16_t> out);
    // Writes `words` to consecutive holding registers from `address` in one request.
    Result<void> write(int address, std::span<const std::uint16_t> words);
    // Function 23 in one request: writes `words` from `write_address`, then reads `out.size()`
    // registers from `read_address` (docs/protocols.md "One round trip"). Errc::not_supported
    // when the controller answers exception 01 (it has no function 23).
    Result<void> write_read(int write_address, std::span<const std::uint16_t> words,
                            int read_address, std::span<std::uint16_t> out);

    const LinkConfig& config() const { return config_; }
    Clock& clock() { return clock_; }

  private:
    enum class Failure { none, link, timeout, retriable, fatal };

    // Runs one request (returns libmodbus's result, −1 with errno on failure) with the
    // policy above; `op`, `address` and `count` name it in messages.
    template <class Request>
    Result<void> transact(const char* op, int address, int count, Request&& request);
    // Opens the link unless the backoff after repeated link failures has not yet passed.
    Result<void> ensure_open();
    Result<void> open_now();
    // A timeout, a broken connection or a failed open: closes and schedules the next open.
    void link_failed();
    static Failure classify(int err);
    // A failure the link retries is a warning, as no caller sees it; one it returns is a debug
    // line only, as its caller reports it (a warning too would say a fatal error twice).
    void log(bool retried, std::string_view what);

    LinkConfig config_;
    Clock& clock_;
    std::string name_;
    StatsUpdate stats_;
    std::shared_ptr<spdlog::logger> log_;
    _modbus* ctx_ = nullptr;
    bool ever_opened_ = false;
    int last_errno_ = 0;     // errno of the last request that failed (0 after a success)
    int link_failures_ = 0;  // consecutive timeouts, broken connections and failed opens
    Clock::time_point next_open_at_{};
};

}  // namespace gyrocal::drivers::modbus
