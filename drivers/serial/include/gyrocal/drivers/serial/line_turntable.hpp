#pragma once
// `serial-turntable`: a turntable controller speaking the ASCII line protocol (docs/protocols.md
// "Protocols", protocol/line_protocol.hpp) over a serial port.
//
// Every request is one checksummed line and waits at most `timeout_ms` (real time: the serial
// read timeout) for its reply. A line that is not a reply — noise, a partial line, an answer to
// an older request — is discarded and counted in DeviceStats::garbage; a line with a bad
// checksum in DeviceStats::bad_checksums. A timeout or a damaged reply is retried up to
// `retries` more times, except for the requests that must not run twice (MVR, a relative move;
// TRG, a latch): their damaged reply is an error, since the controller may have acted on them.
// End of file on the port (the controller hung up, a USB adapter unplugged) reopens the same
// path with a bounded back-off (reconnect_ms, counted in DeviceStats::reconnects) and asks a
// safe request again. MVR and TRG are not resent blindly: after a hang-up between the request
// and its reply the driver reads the controller's state back (docs/protocols.md "A hang-up on
// a request that must not be repeated blindly"): LAT? for TRG (its id is the last latch's),
// TGT? before and after MVR (a changed target means the move was accepted), then takes the
// request as done or sends it again, and writes what it found to its device log; a controller
// without TGT? (ERR 4) fails such an MVR with the reason, once said in the device log. A
// device that does not come back in time is Errc::io and DeviceState::fault. ERR
// replies map to Errc: 1 invalid_state, 2 fault, 3 not_supported, anything else protocol.
//
// An e-stop is the table's state, not the link's: status() reports it (fault, estop) and the
// controller refuses motion (ERR 2 → Errc::fault) until clear_fault(); the device stays active.
// A POS? reply whose status carries the fault or e-stop bit is Errc::fault at once (issue
// 16.3): a position read from a faulted table is no reading.
//
// Lifecycle and threading as Device: unconfigured → connected (port open, controller answered
// IDN?) → active. One thread calls it.

#include <spdlog/fwd.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/protocol/line_protocol.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/drivers/serial/config.hpp"
#include "gyrocal/drivers/serial/serial_link.hpp"

namespace gyrocal::drivers::serial {

class LineTurntable final : public Turntable, public AxisPointer, public PositionLatch {
  public:
    // `log`: the host's logger for this device (HostContext::logger); null: nowhere.
    LineTurntable(std::string name, TurntableParams params, Clock& clock,
                  std::shared_ptr<spdlog::logger> log = nullptr);
    ~LineTurntable() override;

    AxisPointer* axis_pointer() override { return this; }
    PositionLatch* position_latch() override {
        return latch_mode() != LatchMode::none ? this : nullptr;
    }

    // AxisPointer: PNT.
    Result<void> set_pointing(Pointing pointing) override;
    // PositionLatch: polls LAT? on the station clock (every poll_interval_ms, up to
    // timeout_ms) until the controller reports the latch of `trigger`.
    Result<TablePosition> latched_position(std::uint32_t trigger) override;
    // PositionLatch: TRG <id> (latch: command).
    Result<void> request_latch(std::uint32_t trigger) override;

    const TurntableParams& params() const { return params_; }

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<void> do_zero() override;
    Result<void> do_move_to(Angle target, AngularRate rate) override;
    Result<void> do_move_by(Angle delta, AngularRate rate) override;
    Result<void> do_spin(AngularRate rate) override;
    Result<void> do_stop() override;
    Result<void> do_emergency_stop() override;
    Result<void> do_clear_fault() override;
    Result<TablePosition> do_position() override;
    Result<TableStatus> do_status() override;
    Result<Pointing> do_pointing() override;

  private:
    enum class Retry { safe, unsafe };
    // Sends `request` and returns the reply payload that starts with `keyword` (an ERR reply
    // becomes its Errc), retrying as the class comment says.
    Result<std::string> transact(const std::string& request, std::string_view keyword, Retry retry);
    // transact() for a command answered "OK <command>".
    Result<void> command(const std::string& request, std::string_view command_name, Retry retry);
    // Reopens a hung-up port (SerialLink::reopen, reconnect_ms), counting the reconnect, and
    // asks IDN? again: a different reply is another device at the path, not this controller.
    // On failure the device is faulted with a message saying what happened.
    Result<void> reconnect(const std::string& cause);
    // Counts a line that was not the reply: bad checksum or garbage.
    void discard(const std::string& line);
    Error failed(Error error);
    // TGT? → the controller's target; nullopt (and tgt_supported_ false, said once) when it
    // answers ERR 4, an error for anything else.
    Result<std::optional<double>> target();
    // A line for the device log (nowhere without a logger).
    void note(const std::string& line);

    TurntableParams params_;
    Clock& clock_;
    SerialLink link_;
    protocol::LineFramer framer_;
    bool partial_pending_ = false;  // the framer holds the start of a line
    // Set by transact() when the link hung up after the request went out and before its reply:
    // the controller may have acted on it.
    bool hung_up_after_send_ = false;
    bool tgt_supported_ = true;
    // The IDN? reply at connect; a reopened port must answer the same (reconnect()).
    std::string identity_;
    bool verifying_identity_ = false;
    std::shared_ptr<spdlog::logger> log_;
};

}  // namespace gyrocal::drivers::serial
