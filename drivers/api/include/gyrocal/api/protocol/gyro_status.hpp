#pragma once
// Status bits of one gyro sample, the same on the CAN and the serial link of the gyro
// data-acquisition module.

#include <cstdint>

namespace gyrocal::protocol {

inline constexpr std::uint8_t kStatusLatched = 0x01;    // the sample answers a trigger
inline constexpr std::uint8_t kStatusStreaming = 0x02;  // sent by the periodic stream
inline constexpr std::uint8_t kStatusWarmup = 0x04;     // the instrument is not yet stable
inline constexpr std::uint8_t kStatusFault = 0x80;      // the instrument reports a fault

}  // namespace gyrocal::protocol
