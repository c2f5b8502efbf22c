#pragma once
// Status bits of one gyro sample, the same on the CAN and the serial link of the gyro
// data-acquisition module, and their decoding into the typed status every sample carries
// (drivers::GyroStatus): the bits stop at the driver, which calls decode_gyro_status().

#include <cstdint>

#include "gyrocal/api/gyro_daq.hpp"

namespace gyrocal::protocol {

inline constexpr std::uint8_t kStatusLatched = 0x01;    // the sample answers a trigger
inline constexpr std::uint8_t kStatusStreaming = 0x02;  // sent by the periodic stream
inline constexpr std::uint8_t kStatusWarmup = 0x04;     // the instrument is not yet stable
inline constexpr std::uint8_t kStatusFault = 0x80;      // the instrument reports a fault

// What `bits` say of the instrument. Latched and streaming are the frame's kind, not the
// instrument's state: a driver reads them to route the sample (GyroSample::trigger).
inline drivers::GyroStatus decode_gyro_status(std::uint8_t bits) {
    return {.fault = (bits & kStatusFault) != 0, .warmup = (bits & kStatusWarmup) != 0};
}

}  // namespace gyrocal::protocol
