#pragma once
// `stream-turntable`: one driver for every ASCII turntable controller, spoken to as its
// protocol file says (protocol_file.hpp, gyrocal-protocol(5), docs/connecting.md), over a
// serial line or TCP (stream_link.hpp).
//
// Each operation of the Turntable interface runs its steps: the command is formatted, the
// checksum and out-terminator appended, and every line that comes back within the step's
// timeout is checked (checksum: a bad one counts in DeviceStats::bad_checksums and is a damaged
// reply, retried), tried against the file's error_reply (the controller's error, mapped by its
// code) and then against the step's reply. A line that matches neither, or whose echoed field
// (a trigger id) differs from the one sent, is a late answer or noise: DeviceStats::garbage.
// A timeout or a damaged reply is retried `retries` more times unless the step says
// `repeatable: false`; after a hang-up (end of file) the link is reopened within reconnect_ms
// and a non-repeatable request is resolved by reading state back, as the native line driver
// does (docs/protocols.md "A hang-up on a request that must not be repeated blindly"): the
// `target` operation before and after a move_by, the `latched` operation after a latch.
//
// A step with check_error asks the error_query after it; a reply field `error` other than
// no_error, a `faults` word with a bit set, or a `state` that means fault make status() and
// position() fail with Errc::fault and the controller's own text (the file's errors: and
// fault_bits:), so that a run stops saying what the controller said. A `status` word's fault
// or e-stop bit is reported as the status flags (TableStatus::fault, estop), as the native
// line driver does, and fails position().
//
// Lifecycle and threading as Device: unconfigured → connected (link open, identify answered)
// → active (the init sequence ran). One thread calls it.

#include <spdlog/fwd.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/drivers/stream/protocol_file.hpp"
#include "gyrocal/drivers/stream/stream_link.hpp"

namespace gyrocal::drivers::stream {

struct StreamParams {
    std::string protocol_path;  // as the station file gave it
    std::string device;         // a serial line, or
    std::int64_t baud = 115200;
    std::string tcp_host;  // a TCP endpoint
    std::string tcp_port;
    std::optional<int> timeout_ms;  // overrides the protocol file's
    std::optional<int> retries;     // overrides the protocol file's
    int poll_interval_ms = 10;
    int reconnect_ms = 5000;
    double max_rate_deg_s = 300.0;
    double accel_deg_s2 = 0.0;
    LatchMode latch = LatchMode::none;
};

// One request and what came of it, for `gyrocal probe`.
struct Exchange {
    std::string operation;
    std::string sent;                   // bytes as sent, terminator and checksum included
    std::vector<std::string> received;  // every line that came back, as received
    std::optional<Values> fields;       // the reply's fields, when one parsed
    std::string outcome;                // "ok", or the error
};

class StreamTurntable final : public Turntable, public AxisPointer, public PositionLatch {
  public:
    StreamTurntable(std::string name, StreamParams params, ProtocolFile protocol, Clock& clock,
                    std::shared_ptr<spdlog::logger> log = nullptr);
    ~StreamTurntable() override;

    AxisPointer* axis_pointer() override {
        return protocol_.find("set_pointing") != nullptr ? this : nullptr;
    }
    PositionLatch* position_latch() override {
        return latch_mode() != LatchMode::none && protocol_.find("latched") != nullptr ? this
                                                                                       : nullptr;
    }

    Result<void> set_pointing(Pointing pointing) override;
    Result<TablePosition> latched_position(std::uint32_t trigger) override;
    Result<void> request_latch(std::uint32_t trigger) override;

    // Runs one operation of the file by name with `args`; its replies' fields, merged.
    Result<Values> run(std::string_view operation, const Values& args);
    // `gyrocal probe --raw`: sends `line` (checksum and terminator appended) and returns every
    // line received within `wait`.
    Result<std::vector<std::string>> raw(const std::string& line, std::chrono::milliseconds wait);
    // Called with every exchange (null: none).
    void set_tracer(std::function<void(const Exchange&)> tracer) { tracer_ = std::move(tracer); }

    const ProtocolFile& protocol() const { return protocol_; }
    const StreamParams& params() const { return params_; }

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<void> do_activate() override;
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
    Result<Values> exchange(std::string_view operation, const Step& step, const Values& args);
    Result<Values> steps(std::string_view operation, const std::vector<Step>& steps,
                         const Values& args);
    Result<void> check_error(std::string_view operation, const std::string& request);
    // A step's `until`: status polled on the station clock until the flag is set.
    Result<void> wait_for_flag(std::string_view operation, const Step& step);
    // The error a code stands for, with the controller's text.
    // `reply`: the controller's error answer as received, empty for a queried code.
    Error coded_error(const Value& code, const std::string& text, const std::string& request,
                      const std::string& reply);
    // Errc::fault with the controller's words when `v` says the controller is in fault
    // (error, faults or a state meaning fault); nothing otherwise.
    std::optional<Error> fault_in(const Values& v, std::string_view operation);
    Result<void> simple(std::string_view operation, const Values& args);
    // The position operation's angle in the controller's own zero, checked for faults.
    Result<double> raw_position();
    Result<void> reconnect(const std::string& cause);
    Error failed(Error error);
    std::vector<std::string> split_lines(const std::vector<std::uint8_t>& bytes);
    int timeout_of(const Step& step) const;
    void note(const std::string& line);

    StreamParams params_;
    ProtocolFile protocol_;
    Clock& clock_;
    std::unique_ptr<StreamLink> link_;
    std::string partial_;  // the start of a line not yet terminated
    bool hung_up_after_send_ = false;
    // The identify reply's fields at connect, asked again after every reopen: a freed
    // /dev/ttyUSB0 or TCP address may be another controller's by then.
    std::string identity_;
    bool verifying_identity_ = false;
    bool target_supported_ = true;
    // The table's zero in the controller's degrees, for a file without a zero operation.
    double offset_deg_ = 0.0;
    std::function<void(const Exchange&)> tracer_;
    std::shared_ptr<spdlog::logger> log_;
};

// The station file's `driver:` for stream-turntable; nothing when a diagnostic was added.
// `protocol:` is taken relative to the station file's folder.
std::optional<StreamParams> read_stream_params(const YAML::Node& node, const std::string& prefix,
                                               const std::string& file, DiagnosticSink& sink);
extern const char* const kStreamTurntableParameters;

}  // namespace gyrocal::drivers::stream
