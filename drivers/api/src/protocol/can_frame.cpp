#include "gyrocal/api/protocol/can_frame.hpp"

#include <cstring>
#include <string>

namespace gyrocal::protocol {

namespace {
constexpr std::size_t kLenOffset = 4;
constexpr std::size_t kDataOffset = 8;
}  // namespace

std::array<std::uint8_t, kCanFrameSize> to_wire(const CanFrame& frame) {
    std::array<std::uint8_t, kCanFrameSize> bytes{};
    // memcpy writes the id in host order, which is what the kernel's canid_t holds.
    std::memcpy(bytes.data(), &frame.id, sizeof frame.id);
    bytes[kLenOffset] = frame.len;
    std::memcpy(bytes.data() + kDataOffset, frame.data.data(), frame.data.size());
    return bytes;
}

Result<CanFrame> from_wire(std::span<const std::uint8_t> bytes) {
    if (bytes.size() != kCanFrameSize) {
        return make_error(Errc::protocol, "a CAN frame is " + std::to_string(kCanFrameSize) +
                                              " bytes, got " + std::to_string(bytes.size()));
    }
    CanFrame frame;
    std::memcpy(&frame.id, bytes.data(), sizeof frame.id);
    frame.len = bytes[kLenOffset];
    if (frame.len > kCanMaxLen) {
        return make_error(Errc::protocol,
                          "CAN frame length " + std::to_string(frame.len) + " exceeds 8");
    }
    std::memcpy(frame.data.data(), bytes.data() + kDataOffset, frame.data.size());
    return frame;
}

}  // namespace gyrocal::protocol
