#pragma once
// The one rule for a gyro DAQ's sample sequence numbers, whatever link carries them (8 bits on
// CAN, 16 on serial), and for the stream buffer a driver keeps for take_samples(). Every gyro
// driver feeds each received sample's wire number to a SampleSequencer before anything else,
// and queues the streamed samples it accepts in a SampleQueue.
//
// W = 2^bits is the window of the wire numbers, H = W/2 half of it, and d = (wire − last
// accepted wire) mod W:
//
// | case     | when                        | verdict   | sequence | lost_before | counted in    |
// |----------|-----------------------------|-----------|----------|-------------|---------------|
// | first    | none accepted since reset() | accepted  | = wire   | 0           | -             |
// | in order | d = 1                       | accepted  | + 1      | 0           | -             |
// | gap      | 2 <= d < H                  | accepted  | + d      | d - 1       | lost + d - 1  |
// | wrap     | wire < last, d < H          | as in order or gap: d is taken modulo W            |
// | repeat   | d = 0                       | discarded | same     | -           | duplicate + 1 |
// | late     | H <= d < W (1 to H behind)  | discarded | same     | -           | late + 1      |
// | overflow | a push finds the queue full | the oldest queued sample is dropped | lost + 1      |
//
// - A repeat is never a loss, and a late frame never undoes one: a sample counted as lost
//   whose frame comes later (reordered) is discarded as late and stays lost.
// - Only accepted samples move the rule on (the last accepted wire number), are unwrapped into
//   GyroSample::sequence and reach the caller. A driver counts every outcome in its
//   DeviceStats (count_in: frames_lost, frames_duplicate, frames_late).
// - Overflow: the queue holds at most `capacity` samples; a push beyond drops the oldest, whose
//   lost_before plus the sample itself move onto the new oldest, so the next sample taken says
//   how many are missing just before it. A driver adds each drop to DeviceStats::frames_lost.
//   It is not an error: the run goes on, and the loss is in the record.
// - Limit: `bits` bits cannot tell H − 1 or more samples missing in a row (127 on CAN, 32767
//   on serial) from a late frame, nor W + n missing from n. After such a jump the frames are
//   discarded as late (the one that comes round to the last accepted number as a duplicate)
//   until their numbers are less than H ahead of the last accepted one again, and the unwrapped
//   sequence then lags the DAQ's by a multiple of W. A driver must be read often enough that
//   fewer than H − 1 samples in a row go missing.
//
// Pure, no I/O; one per sample stream; not thread-safe.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <limits>
#include <utility>
#include <vector>

#include "gyrocal/api/gyro_daq.hpp"

namespace gyrocal::drivers {
struct DeviceStats;
}

namespace gyrocal::protocol {

enum class SequenceVerdict : std::uint8_t {
    accepted,   // first, in order, after a gap, across a wrap
    duplicate,  // the last accepted number again: discarded
    late,       // older than the last accepted (within H): discarded
};

const char* to_string(SequenceVerdict verdict);

struct SequenceOutcome {
    SequenceVerdict verdict = SequenceVerdict::accepted;
    std::uint64_t sequence = 0;     // unwrapped; for a discarded frame, the last accepted one's
    std::uint32_t lost_before = 0;  // samples missing just before this one (accepted only)

    bool operator==(const SequenceOutcome&) const = default;
};

class SampleSequencer {
  public:
    // bits: the width of the wire's sequence number, 2 to 32; otherwise std::invalid_argument.
    explicit SampleSequencer(int bits);

    // The verdict on the next received wire number (bits above `bits` are ignored).
    SequenceOutcome next(std::uint32_t wire);
    // The next wire number starts the stream afresh (the "first" row), e.g. on a new link.
    void reset();

    int bits() const { return bits_; }

  private:
    int bits_;
    std::uint32_t mask_;
    std::uint32_t half_;
    bool started_ = false;
    std::uint32_t last_wire_ = 0;
    std::uint64_t sequence_ = 0;
};

// Adds an outcome to a device's stats, as the table's last column says: lost_before to
// frames_lost, a duplicate to frames_duplicate, a late frame to frames_late.
void count_in(drivers::DeviceStats& stats, const SequenceOutcome& outcome);

// Adds without wrapping: a lost count saturates at the largest uint32.
inline std::uint32_t add_lost(std::uint32_t a, std::uint64_t b) {
    constexpr std::uint64_t kMax = std::numeric_limits<std::uint32_t>::max();
    return static_cast<std::uint32_t>(std::min<std::uint64_t>(kMax, std::uint64_t{a} + b));
}

// The lost_before of the first sample after a link was reopened (gyro_daq.hpp says why).
inline constexpr std::uint32_t kLostUnknown = drivers::kLostUnknown;

// Streamed samples a driver keeps for take_samples(): about 5.5 minutes at 200 Hz, a few MB.
inline constexpr std::size_t kStreamQueueCapacity = 65536;

// The bounded stream buffer of the "overflow" row. Sample has a std::uint32_t lost_before
// (GyroSample).
template <class Sample>
class SampleQueue {
  public:
    // capacity >= 1.
    explicit SampleQueue(std::size_t capacity = kStreamQueueCapacity)
        : capacity_(capacity < 1 ? 1 : capacity) {}

    // Appends `sample`; returns how many queued samples it pushed out (0 or 1), each one lost.
    std::size_t push(Sample sample) {
        queue_.push_back(std::move(sample));
        std::size_t dropped = 0;
        while (queue_.size() > capacity_) {
            const std::uint64_t carry = std::uint64_t{queue_.front().lost_before} + 1U;
            queue_.pop_front();
            queue_.front().lost_before = add_lost(queue_.front().lost_before, carry);
            ++dropped;
        }
        return dropped;
    }

    // Every queued sample, oldest first; the queue is then empty.
    std::vector<Sample> take() {
        std::vector<Sample> out(std::make_move_iterator(queue_.begin()),
                                std::make_move_iterator(queue_.end()));
        queue_.clear();
        return out;
    }

    void clear() { queue_.clear(); }
    std::size_t size() const { return queue_.size(); }
    std::size_t capacity() const { return capacity_; }

  private:
    std::size_t capacity_;
    std::deque<Sample> queue_;
};

}  // namespace gyrocal::protocol
