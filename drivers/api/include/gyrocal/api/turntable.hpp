#pragma once
// The reference standard: a precision low-speed turntable (clause 6.1), as DESIGN "Devices"
// describes it. Lifecycle and threading as Device. Angles are relative to the table's zero;
// a move_to beyond 360° is a move through more than one turn (the axis is unwrapped).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/pointing.hpp"
#include "gyrocal/api/units.hpp"

namespace gyrocal {
class YamlMapReader;
}

namespace gyrocal::drivers {

struct TableStatus {
    bool ready = false;
    bool moving = false;
    bool in_position = false;
    bool fault = false;
    bool estop = false;
    bool remote = false;         // under host control
    bool pointing_busy = false;  // re-pointing its axis
    int fault_code = 0;
};

struct TablePosition {
    Angle angle;
    Clock::time_point t;                   // host time the reading was taken
    std::optional<std::uint32_t> trigger;  // set for a position latched at a trigger
    // The in-position bit read with a latch, where the controller's reply carries it (the
    // Modbus state block): false means the latch was taken out of position.
    std::optional<bool> in_position = std::nullopt;
};

struct TableLimits {
    AngularRate max_rate = AngularRate::deg_per_s(300.0);
    double accel_deg_s2 = 0.0;  // 0 when the controller does not say
};

// Optional capability: a table that points its own axis (motorised). A table without it needs
// an operator to re-point (the session prompts).
class AxisPointer {
  public:
    virtual ~AxisPointer() = default;
    virtual Result<void> set_pointing(Pointing pointing) = 0;
};

// How the table's position is latched at a trigger (docs/devices.md "Trigger contract"), the driver
// section's `latch:`:
//   command   the host asks for it: at each trigger the station sends the controller a latch
//             request under the trigger's id (Modbus command 9, line protocol TRG);
//   hardware  the trigger's line (or the DAQ's trigger output) is wired to the controller's
//             latch input: the host only reads the latch back;
//   none      nothing latches: the position is read right after the trigger and the reading
//             carries the measured skew and a flag.
enum class LatchMode { command, hardware, none };
std::string_view to_string(LatchMode mode);
std::optional<LatchMode> parse_latch_mode(std::string_view text);
// A driver section's `latch:` (one of the three words), or nullopt when absent or wrong (the
// reader has the diagnostic).
std::optional<LatchMode> read_latch_mode(YamlMapReader& reader);

// Optional capability: a controller that latches its position on a trigger.
class PositionLatch {
  public:
    virtual ~PositionLatch() = default;
    // Latches the position now under `trigger` (latch: command).
    virtual Result<void> request_latch(std::uint32_t trigger) = 0;
    // The position latched at `trigger`, once the controller has it.
    virtual Result<TablePosition> latched_position(std::uint32_t trigger) = 0;
};

// Optional capability: a controller that keeps its last latches (a FIFO), so that the latches
// of a reading window, taken at its triggers by the table's latch input (latch: hardware), are
// read back in one request at the window's end instead of one round trip a trigger
// (docs/protocols.md "The latch FIFO").
class LatchFifo {
  public:
    virtual ~LatchFifo() = default;
    // How many latches one read returns.
    virtual std::size_t depth() const = 0;
    // The positions latched at `triggers` (at most depth() of them), in their order, in one
    // request; nullopt for a trigger the FIFO does not hold. TablePosition::in_position is
    // the status at that latch. Errc::fault when an entry's status carries a fault or e-stop.
    virtual Result<std::vector<std::optional<TablePosition>>> latched_positions(
        std::span<const std::uint32_t> triggers) = 0;
};

class Turntable : public Device {
  public:
    explicit Turntable(std::string name) : Device(DeviceKind::turntable, std::move(name)) {}

    Result<void> zero();
    Result<void> move_to(Angle target, AngularRate rate);
    Result<void> move_by(Angle delta, AngularRate rate);
    Result<void> spin(AngularRate rate);
    Result<void> stop();
    // Allowed in any connected state, never refused for being "busy".
    Result<void> emergency_stop();
    Result<void> clear_fault();
    Result<TablePosition> position();
    Result<TableStatus> status();
    Result<Pointing> pointing();
    TableLimits limits() const { return limits_; }
    // How the position is latched at a trigger; none unless the driver says (and then
    // position_latch() is non-null for command and hardware).
    LatchMode latch_mode() const { return latch_mode_; }

    virtual AxisPointer* axis_pointer() { return nullptr; }
    virtual PositionLatch* position_latch() { return nullptr; }
    // Present when the controller has a latch FIFO and latch is hardware.
    virtual LatchFifo* latch_fifo() { return nullptr; }

  protected:
    virtual Result<void> do_zero() = 0;
    virtual Result<void> do_move_to(Angle target, AngularRate rate) = 0;
    virtual Result<void> do_move_by(Angle delta, AngularRate rate) = 0;
    virtual Result<void> do_spin(AngularRate rate) = 0;
    virtual Result<void> do_stop() = 0;
    virtual Result<void> do_emergency_stop() = 0;
    virtual Result<void> do_clear_fault() = 0;
    virtual Result<TablePosition> do_position() = 0;
    virtual Result<TableStatus> do_status() = 0;
    virtual Result<Pointing> do_pointing() = 0;
    void set_limits(TableLimits limits) { limits_ = limits; }
    void set_latch_mode(LatchMode mode) { latch_mode_ = mode; }

  private:
    TableLimits limits_;
    LatchMode latch_mode_ = LatchMode::none;
};

}  // namespace gyrocal::drivers
