#include "gyrocal/api/protocol/sample_sequencer.hpp"

#include <stdexcept>
#include <string>

#include "gyrocal/api/device.hpp"

namespace gyrocal::protocol {

const char* to_string(SequenceVerdict verdict) {
    switch (verdict) {
        case SequenceVerdict::accepted:
            return "accepted";
        case SequenceVerdict::duplicate:
            return "duplicate";
        case SequenceVerdict::late:
            return "late";
    }
    return "?";
}

SampleSequencer::SampleSequencer(int bits) : bits_(bits) {
    if (bits < 2 || bits > 32) {
        throw std::invalid_argument("SampleSequencer: bits must be 2 to 32, got " +
                                    std::to_string(bits));
    }
    mask_ = bits == 32 ? 0xFFFFFFFFU : (std::uint32_t{1} << bits) - 1U;
    half_ = std::uint32_t{1} << (bits - 1);
}

SequenceOutcome SampleSequencer::next(std::uint32_t wire) {
    wire &= mask_;
    if (!started_) {
        started_ = true;
        last_wire_ = wire;
        sequence_ = wire;
        return {SequenceVerdict::accepted, sequence_, 0};
    }
    // The rows of the header's table, by d = (wire - last accepted) mod W.
    const std::uint32_t d = (wire - last_wire_) & mask_;
    if (d == 0) {
        return {SequenceVerdict::duplicate, sequence_, 0};
    }
    if (d >= half_) {
        return {SequenceVerdict::late, sequence_, 0};
    }
    last_wire_ = wire;
    sequence_ += d;
    return {SequenceVerdict::accepted, sequence_, d - 1U};
}

void count_in(drivers::DeviceStats& stats, const SequenceOutcome& outcome) {
    switch (outcome.verdict) {
        case SequenceVerdict::accepted:
            stats.frames_lost += outcome.lost_before;
            break;
        case SequenceVerdict::duplicate:
            ++stats.frames_duplicate;
            break;
        case SequenceVerdict::late:
            ++stats.frames_late;
            break;
    }
}

void SampleSequencer::reset() {
    started_ = false;
    last_wire_ = 0;
    sequence_ = 0;
}

}  // namespace gyrocal::protocol
