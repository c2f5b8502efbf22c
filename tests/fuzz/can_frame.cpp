// Fuzz target: classical CAN frames (protocol::from_wire) and the gyro DAQ's frame codecs on
// them (gyro_can.hpp), under the default layout and a 16-bit-counter one. The input is a
// sequence of 16-byte struct can_frame records; a short tail checks the size error. Decoders
// report errors as Result / nullopt, never by throwing, so nothing is caught. What decodes is
// encoded again and must decode to the same value.

#include "gyrocal/api/protocol/can_frame.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "fuzz_support.hpp"
#include "gyrocal/api/protocol/gyro_can.hpp"

namespace {

using namespace gyrocal::protocol;

void check_wire(std::span<const std::uint8_t> bytes, const CanFrame& frame) {
    GYROCAL_FUZZ_CHECK(frame.len <= kCanMaxLen);
    // to_wire writes __pad, __res0 and len8_dlc (bytes 5-7) as zero; the rest must be as read.
    const auto wire = to_wire(frame);
    for (std::size_t i = 0; i < kCanFrameSize; ++i) {
        GYROCAL_FUZZ_CHECK(wire[i] == (i >= 5 && i <= 7 ? 0 : bytes[i]));
    }
    const auto back = from_wire(wire);
    GYROCAL_FUZZ_CHECK(back.ok() && back.value() == frame);
}

void check_single(const GyroCanLayout& layout, const CanFrame& frame) {
    if (const auto command = decode_command(layout, frame)) {
        const auto [code, arg] = command.value();
        const auto again = decode_command(layout, encode_command(layout, code, arg));
        GYROCAL_FUZZ_CHECK(again.ok() && again.value() == command.value());
    }
    if (const auto reply = decode_reply(layout, frame)) {
        const auto [code, result] = reply.value();
        const auto again = decode_reply(layout, encode_reply(layout, code, result));
        GYROCAL_FUZZ_CHECK(again.ok() && again.value() == reply.value());
    }
    if (const auto sync = decode_sync(layout, frame)) {
        GYROCAL_FUZZ_CHECK(decode_sync(layout, encode_sync(layout, *sync)) == sync);
    }
    if (const auto heartbeat = decode_heartbeat(layout, frame)) {
        GYROCAL_FUZZ_CHECK(decode_heartbeat(layout, encode_heartbeat(layout, *heartbeat)) ==
                           heartbeat);
    }
}

void check_pair(const GyroCanLayout& layout, const CanFrame& a, const CanFrame& b) {
    const auto sample = decode_sample(layout, a, b);
    if (!sample) {
        return;
    }
    const GyroSampleWire& s = sample.value();
    GYROCAL_FUZZ_CHECK(s.angle_ndeg >= kMinAngleNdeg && s.angle_ndeg <= kMaxAngleNdeg);
    GYROCAL_FUZZ_CHECK(layout.counter_bits == 32 || s.counter <= 0xFFFFU);
    // Every decoded angle fits 56 bits, so it must encode again.
    const auto frames = encode_sample(layout, s);
    GYROCAL_FUZZ_CHECK(frames.ok());
    const auto again = decode_sample(layout, frames.value().first, frames.value().second);
    GYROCAL_FUZZ_CHECK(again.ok() && again.value() == s);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const GyroCanLayout kDefault{};
    static const GyroCanLayout kShortCounter = [] {
        GyroCanLayout layout;
        layout.counter_bits = 16;
        return layout;
    }();

    const std::span<const std::uint8_t> input{data, size};
    std::optional<CanFrame> previous;
    for (std::size_t offset = 0; offset < size; offset += kCanFrameSize) {
        const auto bytes = input.subspan(offset, std::min(kCanFrameSize, size - offset));
        const auto frame = from_wire(bytes);
        GYROCAL_FUZZ_CHECK(frame.ok() == (bytes.size() == kCanFrameSize && bytes[4] <= kCanMaxLen));
        if (!frame) {
            previous.reset();
            continue;
        }
        check_wire(bytes, frame.value());
        for (const auto* layout : {&kDefault, &kShortCounter}) {
            check_single(*layout, frame.value());
            if (previous) {
                check_pair(*layout, *previous, frame.value());
            }
        }
        previous = frame.value();
    }
    return 0;
}
