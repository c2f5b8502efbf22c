#pragma once
// Classical CAN frames as the bytes of SocketCAN's `struct can_frame`, without including the
// Linux headers, so the codecs and their tests build and run where AF_CAN is missing (a
// container, a CI runner). The gyro driver reads and writes these 16 bytes on a raw CAN
// socket; the simulator writes them to a vcan interface.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "gyrocal/api/result.hpp"

namespace gyrocal::protocol {

inline constexpr std::size_t kCanFrameSize = 16;           // sizeof(struct can_frame)
inline constexpr std::uint32_t kCanEffFlag = 0x80000000U;  // CAN_EFF_FLAG: 29-bit id
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000U;  // CAN_RTR_FLAG: remote request
inline constexpr std::uint32_t kCanErrFlag = 0x20000000U;  // CAN_ERR_FLAG: error frame
inline constexpr std::uint32_t kCanSffMask = 0x000007FFU;  // CAN_SFF_MASK: 11-bit id
inline constexpr std::size_t kCanMaxLen = 8;               // CAN_MAX_DLEN

struct CanFrame {
    std::uint32_t id = 0;  // can_id with the EFF/RTR/ERR flags in its top bits
    std::uint8_t len = 0;  // payload bytes, 0..8
    std::array<std::uint8_t, 8> data{};

    bool operator==(const CanFrame&) const = default;
};

// The layout of Linux's struct can_frame: bytes 0-3 can_id in host order (little-endian on
// the hosts the station runs on), 4 len (can_dlc), 5 __pad, 6 __res0, 7 len8_dlc (all three
// written 0), 8-15 data. tests/unit/api/can_frame_test.cpp checks this against <linux/can.h>.
std::array<std::uint8_t, kCanFrameSize> to_wire(const CanFrame& frame);

// Errc::protocol if bytes.size() != 16 or len > 8. All eight data bytes are copied as they
// came; only the first len are meaningful.
Result<CanFrame> from_wire(std::span<const std::uint8_t> bytes);

}  // namespace gyrocal::protocol
