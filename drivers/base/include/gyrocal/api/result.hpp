#pragma once
// Errors at a device boundary are values, not exceptions (STYLE "Errors and ownership"): a
// timeout or a bad frame is an expected event on a station, and no exception may cross a
// plugin boundary.

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace gyrocal {

enum class Errc {
    timeout,        // the device did not answer in time
    io,             // the link failed: closed, unplugged, write error
    protocol,       // an answer arrived but is malformed: CRC, checksum, framing, exception code
    invalid_state,  // the request does not fit the device's lifecycle state
    not_supported,  // the device cannot do this (e.g. a table that cannot point its own axis)
    fault,          // the device reports a fault (drive fault, e-stop, bus-off)
    interrupted,    // the caller asked the operation to stop (pause, abort, suspend, shutdown)
    // A parameter the device refuses whatever its state: not finite, a rate out of its range,
    // an unknown pointing (Modbus command_result 5, line protocol ERR 5, DAQ result 2).
    invalid_argument,
};

std::string_view to_string(Errc code);

struct Error {
    Errc code;
    std::string message;

    // "timeout: no reply from slave 1 within 500 ms"
    std::string describe() const;
};

// Either a value or an Error. [[nodiscard]] so an ignored device error is a compile warning.
template <class T>
class [[nodiscard]] Result {
  public:
    Result(T value) : state_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
    Result(Error error) : state_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

    bool ok() const { return std::holds_alternative<T>(state_); }
    explicit operator bool() const { return ok(); }

    const T& value() const& {
        assert(ok());
        return std::get<T>(state_);
    }
    T& value() & {
        assert(ok());
        return std::get<T>(state_);
    }
    T&& value() && {
        assert(ok());
        return std::get<T>(std::move(state_));
    }
    const Error& error() const {
        assert(!ok());
        return std::get<Error>(state_);
    }
    T value_or(T fallback) const { return ok() ? value() : std::move(fallback); }

  private:
    std::variant<T, Error> state_;
};

// Result of an operation that returns nothing but may fail.
template <>
class [[nodiscard]] Result<void> {
  public:
    Result() = default;
    Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT

    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const Error& error() const {
        assert(!ok_);
        return error_;
    }

  private:
    Error error_{Errc::fault, {}};
    bool ok_ = true;
};

inline Error make_error(Errc code, std::string message) {
    return Error{code, std::move(message)};
}

}  // namespace gyrocal
