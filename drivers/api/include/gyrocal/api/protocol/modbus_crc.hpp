#pragma once
// The Modbus RTU frame check. Drivers leave it to libmodbus; the simulator needs it to build
// frames with a deliberately wrong CRC.

#include <cstdint>
#include <span>

namespace gyrocal::protocol {

// CRC-16/MODBUS: reflected polynomial 0xA001 (0x8005), init 0xFFFF, no final xor. On the wire
// the low byte goes first. Check value for "123456789" is 0x4B37.
std::uint16_t crc16_modbus(std::span<const std::uint8_t> bytes);

}  // namespace gyrocal::protocol
