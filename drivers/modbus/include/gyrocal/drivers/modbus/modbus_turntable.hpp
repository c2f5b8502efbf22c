#pragma once
// `modbus-turntable`: a turntable controller over Modbus TCP or RTU whose holding registers are
// laid out by a register map (config/protocols/turntable-modbus.yaml and docs/protocols.md
// "Protocols"), addressed by field name only, so a vendor's controller is a new YAML file.
//
// Reads: status (bit 0 ready, 1 moving, 2 in position, 3 fault, 4 e-stop, 5 remote, 6
// re-pointing) and fault_code, position_deg, pointing, the latch fields, the limits. Commands:
// the whole command block (cmd_target_deg … cmd_trigger_id) in ONE write with a fresh cmd_seq,
// then command_ack is polled until it equals cmd_seq and command_result is the answer (0 ok,
// 1 invalid state, 2 fault, 3 not supported, 4 unknown command). A write retried by the link
// carries the same cmd_seq, so the controller executes it once. A table in e-stop or fault
// shows it in status() and its controller refuses motion (command_result 2 → Errc::fault)
// until clear_fault(); the device itself stays active, since the link is fine.
//
// With latch: hardware and a latch FIFO (docs/protocols.md "The latch FIFO"), the table latches
// at each trigger by itself and latched_positions() reads a window's latches in one request.
//
// Lifecycle as Device: connect() opens the link and reads command_ack (the next cmd_seq
// follows it), the limits and latch_fifo_depth; disconnect() closes it. Threading: one caller (the
// runner); the waits (command acknowledgement, latch) sleep on the station clock.

#include <cstdint>
#include <optional>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/protocol/latch_fifo.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/drivers/modbus/modbus_link.hpp"

namespace gyrocal::drivers::modbus {

struct TurntableConfig {
    LinkConfig link;
    protocol::RegisterMap map;
    int poll_interval_ms = 20;      // between polls of command_ack and of the latch
    int command_timeout_ms = 1000;  // station time to wait for command_ack or a latch
    // `latch:`; absent: command when the map has the latch fields and cmd_trigger_id, else none.
    std::optional<LatchMode> latch;
};

// Command codes of cmd_code (docs/protocols.md "Protocols").
enum class TableCommand : std::uint16_t {
    move_to = 1,
    move_by = 2,
    spin = 3,
    stop = 4,
    emergency_stop = 5,
    clear_fault = 6,
    zero = 7,
    set_pointing = 8,
    latch = 9,
};

class ModbusTurntable final : public Turntable,
                              public AxisPointer,
                              public PositionLatch,
                              public LatchFifo {
  public:
    // Fields the map must have; the rest (fault_code, pointing, latch_*, time_s, limits,
    // cmd_pointing, cmd_trigger_id) are optional and enable what they carry.
    static constexpr const char* kRequiredFields[] = {
        "status",         "position_deg",   "command_result", "command_ack",
        "cmd_target_deg", "cmd_rate_deg_s", "cmd_code",       "cmd_seq"};

    // Throws std::invalid_argument when the map lacks a required field, its command block
    // does not fit one write request (123 registers), or `latch` asks for what the map cannot
    // do (command: cmd_trigger_id and the latch fields; hardware: the latch fields). `log`: the
    // host's logger for this device (HostContext::logger); null: its link's failures are
    // reported nowhere.
    ModbusTurntable(std::string name, TurntableConfig config, Clock& clock,
                    std::shared_ptr<spdlog::logger> log = nullptr);
    ~ModbusTurntable() override;

    // Present when the map has pointing and cmd_pointing / when latch is command or hardware.
    AxisPointer* axis_pointer() override;
    PositionLatch* position_latch() override;
    // Present when latch is hardware and the controller's latch_fifo_depth (read at connect)
    // is above 0: a map with the FIFO's fields on a controller that answers 0 or exception 02
    // there keeps the single-latch registers.
    LatchFifo* latch_fifo() override;

    // LatchFifo: one function 03 of latch_fifo_depth … the last entry.
    std::size_t depth() const override { return static_cast<std::size_t>(fifo_depth_); }
    Result<std::vector<std::optional<TablePosition>>> latched_positions(
        std::span<const std::uint32_t> triggers) override;

    // AxisPointer: command 8. Needs an active device.
    Result<void> set_pointing(Pointing pointing) override;
    // PositionLatch: the latch registers once latch_trigger_id equals `trigger` (polled up to
    // command_timeout_ms), or at once from the reply of its request_latch's function 23. t is
    // host time: now − (time_s − latch_time_s) on the controller; in_position is the status
    // read with it.
    Result<TablePosition> latched_position(std::uint32_t trigger) override;
    // Command 9 with cmd_trigger_id: the controller latches its position now under `trigger`.
    Result<void> request_latch(std::uint32_t trigger) override;

    const LinkConfig& link_config() const { return link_.config(); }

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
    struct Command {
        TableCommand code;
        double target_deg = 0.0;
        double rate_deg_s = 0.0;
        std::uint16_t pointing = 0;
        std::uint32_t trigger = 0;
    };
    // The state block (status … time_s: docs/protocols.md "One round trip") as one read.
    struct Snapshot {
        std::vector<std::uint16_t> words;  // from snapshot_address_
        Clock::time_point t;               // host time of the reply
    };
    // The latch a function-23 reply carried, for latched_position().
    struct Latch {
        std::uint32_t trigger = 0;
        TablePosition position;
        unsigned status = 0;  // the status word read with it
    };
    // Writes the command block with a fresh cmd_seq and waits for its acknowledgement: one
    // function 23 where the controller has it (the reply carries the outcome and, for a
    // latch, the latched position), else a function 16 and one read of the state block.
    Result<void> command(const char* what, const Command& c);
    Result<Snapshot> read_snapshot();
    // A field of the state block (it must be one).
    double snapshot_field(const Snapshot& s, const char* name) const;
    // The latch a snapshot shows, dated on the host clock; nullopt unless it is `trigger`'s.
    std::optional<TablePosition> snapshot_latch(const Snapshot& s, std::uint32_t trigger) const;
    // Reads the fields (all non-null) in one request when they span at most 125 registers.
    Result<void> read_fields(std::span<const protocol::RegisterField* const> fields,
                             std::span<double> values);
    Result<double> read_field(const protocol::RegisterField& field);
    // Errc::fault naming the operation when the status bits say fault (3) or e-stop (4).
    Result<void> fault_in_status(unsigned bits, const char* operation);
    const protocol::RegisterField* field(const char* name) const { return config_.map.find(name); }

    TurntableConfig config_;
    Clock& clock_;
    ModbusLink link_;
    // The command block: [block_address_, block_address_ + block_count_).
    int block_address_ = 0;
    int block_count_ = 0;
    std::uint16_t next_seq_ = 1;
    // The state block [snapshot_address_, + snapshot_count_): 0 when the map's state fields
    // do not fit one read of 125 registers (then no function 23 either).
    int snapshot_address_ = 0;
    int snapshot_count_ = 0;
    bool write_read_ = true;  // false once the controller refused function 23 (exception 01)
    std::optional<Latch> latch_;
    std::optional<protocol::LatchFifoLayout> fifo_layout_;  // the map's, if it has one
    int fifo_depth_ = 0;  // entries read at a time: the controller's, capped at one read's
    std::shared_ptr<spdlog::logger> log_;
};

}  // namespace gyrocal::drivers::modbus
