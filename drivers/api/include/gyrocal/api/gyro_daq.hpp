#pragma once
// The instrument's data-acquisition module (DESIGN "Devices"): the gyro's accumulated count and
// its angle output, latched at a trigger or streamed. Lifecycle and threading as Device.
//
// Counts are unwrapped by the driver into int64 from the DAQ's 16- or 32-bit counter and are
// relative to the last zero(); a count becomes an angle only through K. Lost samples are
// detected from sequence numbers and reported on the sample that follows the gap.

#include <cstdint>
#include <optional>
#include <vector>

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"
#include "gyrocal/api/units.hpp"

namespace gyrocal::drivers {

// What the instrument says of itself with a sample, decoded by its driver from its wire (each
// protocol has its own encoding; protocol/gyro_status.hpp is the CAN and serial DAQs'), so that
// the runner, and whatever else reads samples, knows no DAQ's bits (issue 29 item 3).
struct GyroStatus {
    bool fault = false;   // the instrument reports a fault: the sample is no reading
    bool warmup = false;  // the instrument is not yet stable: a reading taken now is flagged
    bool operator==(const GyroStatus&) const = default;
};

// The lost_before of the first sample after a link was reopened (a hang-up): samples were lost
// meanwhile, how many is unknown. Large enough that a narrow counter followed through a move
// is refused (the gap could hold any number of wraps); the runner says "an unknown number".
inline constexpr std::uint32_t kLostUnknown = 0xFFFF;

struct GyroSample {
    std::uint64_t sequence = 0;            // unwrapped, per stream
    std::int64_t counts = 0;               // since the last zero(), unwrapped
    Angle angle;                           // the instrument's own angle output since its zero
    Clock::time_point t;                   // host receive time
    std::optional<std::uint32_t> trigger;  // set for a latched sample
    std::uint32_t lost_before = 0;         // samples missing just before this one
    GyroStatus status;                     // as the instrument reported it with this sample

    // Samples were lost just before this one, and how many is not known (kLostUnknown).
    bool lost_unknown() const { return lost_before >= kLostUnknown; }
};

class GyroDaq : public Device {
  public:
    explicit GyroDaq(std::string name) : Device(DeviceKind::gyro, std::move(name)) {}

    // Zeroes the DAQ's angle output and takes the count baseline at the same instant.
    Result<void> zero();
    // Waits (on the station clock) for the sample latched at `trigger`, up to `timeout`.
    Result<GyroSample> read_latched(std::uint32_t trigger, Seconds timeout);
    Result<void> start_stream(double rate_hz);
    Result<void> stop_stream();
    // Streamed samples received since the last call, oldest first. Never blocks.
    Result<std::vector<GyroSample>> take_samples();
    // Software trigger over the DAQ's own link, for stations without a trigger line.
    Result<void> software_trigger(std::uint32_t trigger);
    // The width of the DAQ's pulse counter (16 or 32 bits): the unwrapper sees every wrap only
    // if successive samples differ by less than half of 2^bits counts.
    int counter_bits() const { return counter_bits_; }

  protected:
    virtual Result<void> do_zero() = 0;
    virtual Result<GyroSample> do_read_latched(std::uint32_t trigger, Seconds timeout) = 0;
    virtual Result<void> do_start_stream(double rate_hz) = 0;
    virtual Result<void> do_stop_stream() = 0;
    virtual Result<std::vector<GyroSample>> do_take_samples() = 0;
    virtual Result<void> do_software_trigger(std::uint32_t trigger) = 0;
    void set_counter_bits(int bits) { counter_bits_ = bits; }

  private:
    int counter_bits_ = 32;
};

}  // namespace gyrocal::drivers
