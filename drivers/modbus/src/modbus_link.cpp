#include "gyrocal/drivers/modbus/modbus_link.hpp"

#include <modbus/modbus.h>
#include <spdlog/logger.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <optional>

namespace gyrocal::drivers::modbus {

namespace {

using std::chrono::milliseconds;

std::string errno_text(int err) {
    return std::string{modbus_strerror(err)} + " (errno " + std::to_string(err) + ")";
}

}  // namespace

std::string LinkConfig::describe() const {
    if (transport == Transport::tcp) {
        return "tcp " + host + ":" + std::to_string(port) + " unit " + std::to_string(unit_id);
    }
    return "rtu " + device + " " + std::to_string(baud) + " " + std::to_string(data_bits) + parity +
           std::to_string(stop_bits) + " unit " + std::to_string(unit_id);
}

// ---------------------------------------------------------------- the link

ModbusLink::ModbusLink(LinkConfig config, Clock& clock, std::string name, StatsUpdate stats,
                       std::shared_ptr<spdlog::logger> log)
    : config_(std::move(config)),
      clock_(clock),
      name_(std::move(name)),
      stats_(std::move(stats)),
      log_(std::move(log)) {}

ModbusLink::~ModbusLink() {
    close();
}

void ModbusLink::close() {
    if (ctx_ != nullptr) {
        modbus_close(ctx_);
        modbus_free(ctx_);
        ctx_ = nullptr;
    }
}

void ModbusLink::log(bool retried, std::string_view what) {
    if (log_) {
        log_->log(retried ? spdlog::level::warn : spdlog::level::debug, "{}", what);
    }
}

Result<void> ModbusLink::open() {
    close();
    link_failures_ = 0;
    next_open_at_ = clock_.now();
    return ensure_open();
}

Result<void> ModbusLink::open_now() {
    modbus_t* ctx = config_.transport == Transport::tcp
                        ? modbus_new_tcp(config_.host.c_str(), config_.port)
                        : modbus_new_rtu(config_.device.c_str(), config_.baud, config_.parity,
                                         config_.data_bits, config_.stop_bits);
    if (ctx == nullptr) {
        const int err = errno;
        const std::string what = "cannot set up " + config_.describe() + ": " + errno_text(err);
        log(false, what);
        return make_error(Errc::io, name_ + ": " + what);
    }
    const auto timeout_us = static_cast<std::uint32_t>(config_.response_timeout_ms) * 1000U;
    modbus_set_response_timeout(ctx, timeout_us / 1000000U, timeout_us % 1000000U);
    modbus_set_slave(ctx, config_.unit_id);
    if (modbus_connect(ctx) != 0) {
        const int err = errno;
        modbus_free(ctx);
        const std::string what = "cannot open " + config_.describe() + ": " + errno_text(err);
        log(false, what);
        return make_error(Errc::io, name_ + ": " + what);
    }
    if (config_.transport == Transport::rtu) {
        modbus_flush(ctx);  // a late reply to a request that timed out is not ours
    }
    ctx_ = ctx;
    return {};
}

void ModbusLink::link_failed() {
    close();
    ++link_failures_;
    // The first failure reopens at once; each further one before a success waits longer.
    milliseconds wait{0};
    if (link_failures_ > 1) {
        const int doublings = std::min(link_failures_ - 2, 20);
        const long long backoff = static_cast<long long>(config_.reconnect_backoff_ms) << doublings;
        wait = milliseconds{std::min<long long>(backoff, config_.reconnect_backoff_max_ms)};
    }
    next_open_at_ = clock_.now() + wait;
}

Result<void> ModbusLink::ensure_open() {
    if (ctx_ != nullptr) {
        return {};
    }
    const auto now = clock_.now();
    if (now < next_open_at_) {
        const auto left = std::chrono::duration_cast<milliseconds>(next_open_at_ - now).count();
        stats_([](DeviceStats& s) { ++s.errors; });
        return make_error(Errc::io, name_ + ": link down after " + std::to_string(link_failures_) +
                                        " failures; next reconnect in " + std::to_string(left) +
                                        " ms");
    }
    const bool reopening = ever_opened_;
    auto r = open_now();
    if (!r) {
        stats_([](DeviceStats& s) { ++s.errors; });
        link_failed();
        return r;  // open_now logged it
    }
    ever_opened_ = true;
    if (reopening) {
        stats_([](DeviceStats& s) { ++s.reconnects; });
    }
    return {};
}

ModbusLink::Failure ModbusLink::classify(int err) {
    switch (err) {
        case ETIMEDOUT:
        case EAGAIN:
            return Failure::timeout;
        case EMBBADCRC:
        case EMBBADDATA:
        case EMBBADEXC:
        case EMBUNKEXC:
        case EMBMDATA:
        case EMBBADSLAVE:
        case EMBXSBUSY:
        case EMBXACK:
        case EMBXSFAIL:
        case EMBXGPATH:
        case EMBXGTAR:
            return Failure::retriable;
        case EMBXILFUN:
        case EMBXILADD:
        case EMBXILVAL:
        case EMBXNACK:
        case EMBXMEMPAR:
            // The controller refuses the request itself: sending it again cannot help.
            return Failure::fatal;
        default:
            // ECONNRESET, EPIPE, EBADF, EIO, a closed connection (libmodbus: ECONNRESET)…
            return Failure::link;
    }
}

template <class Request>
Result<void> ModbusLink::transact(const char* op, int address, int count, Request&& request) {
    int attempt = 0;
    for (;;) {
        if (auto r = ensure_open(); !r) {
            return r;
        }
        // Latency is the link's real round trip, whatever the station clock is.
        const auto t0 = std::chrono::steady_clock::now();
        const int rc = request(ctx_);
        const int err = errno;
        last_errno_ = rc == count ? 0 : err;
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        if (rc == count) {
            link_failures_ = 0;
            stats_([ms](DeviceStats& s) {
                ++s.requests;
                s.record_latency(ms);
            });
            return {};
        }
        // A reply of the wrong size is malformed data (libmodbus checks it; belt and braces).
        const Failure failure = classify(rc >= 0 ? EMBMDATA : err);
        stats_([failure](DeviceStats& s) {
            ++s.requests;
            ++s.errors;
            if (failure == Failure::timeout) {
                ++s.timeouts;
            }
        });
        const std::string what = std::string{op} + " of " + std::to_string(count) +
                                 " registers at " + std::to_string(address) +
                                 " failed: " + errno_text(rc >= 0 ? EMBMDATA : err);
        const std::string message = name_ + ": " + what;
        std::optional<Error> give_up;
        Errc code = Errc::protocol;
        switch (failure) {
            case Failure::timeout:
            case Failure::link:
                // Close at the first timeout: a dead link must not make every queued request
                // wait its full timeout. The next attempt reopens it (at once the first time).
                link_failed();
                code = failure == Failure::timeout ? Errc::timeout : Errc::io;
                if (clock_.now() < next_open_at_) {
                    give_up =
                        make_error(code, message + "; link closed, reconnecting after a backoff");
                }
                break;
            case Failure::retriable:
                modbus_flush(ctx_);  // drop what is left of a damaged reply
                break;
            case Failure::fatal:
            case Failure::none:
                give_up = make_error(Errc::protocol, message);
                break;
        }
        if (!give_up && attempt >= config_.retries) {
            give_up = make_error(code, message + " (after " + std::to_string(attempt + 1) +
                                           (attempt == 0 ? " attempt)" : " attempts)"));
        }
        log(!give_up, config_.describe() + ": " + what);
        if (give_up) {
            return *give_up;
        }
        ++attempt;
        stats_([](DeviceStats& s) { ++s.retries; });
    }
}

Result<void> ModbusLink::read(int address, std::span<std::uint16_t> out) {
    const int count = static_cast<int>(out.size());
    return transact("read", address, count, [&](modbus_t* ctx) {
        return modbus_read_registers(ctx, address, count, out.data());
    });
}

Result<void> ModbusLink::write(int address, std::span<const std::uint16_t> words) {
    const int count = static_cast<int>(words.size());
    return transact("write", address, count, [&](modbus_t* ctx) {
        return modbus_write_registers(ctx, address, count, words.data());
    });
}

Result<void> ModbusLink::write_read(int write_address, std::span<const std::uint16_t> words,
                                    int read_address, std::span<std::uint16_t> out) {
    const int write_count = static_cast<int>(words.size());
    const int count = static_cast<int>(out.size());
    auto r = transact("write/read", write_address, write_count, [&](modbus_t* ctx) {
        const int rc = modbus_write_and_read_registers(
            ctx, write_address, write_count, words.data(), read_address, count, out.data());
        // transact counts success as its `count` (the words written); a short read is
        // malformed data, as any reply of the wrong size.
        if (rc < 0) {
            return rc;
        }
        return rc == count ? write_count : write_count + 1;
    });
    if (!r && last_errno_ == EMBXILFUN) {
        // Exception 01: the controller has no function 23 (docs/protocols.md "One round trip").
        return make_error(Errc::not_supported, r.error().message);
    }
    return r;
}

}  // namespace gyrocal::drivers::modbus
