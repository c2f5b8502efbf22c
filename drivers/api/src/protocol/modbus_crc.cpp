#include "gyrocal/api/protocol/modbus_crc.hpp"

namespace gyrocal::protocol {

std::uint16_t crc16_modbus(std::span<const std::uint8_t> bytes) {
    // Bitwise rather than table-driven: frames are a few dozen bytes, and this is easy to check
    // against the specification (Modbus over serial line V1.02, 6.2.2).
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t byte : bytes) {
        crc ^= byte;
        for (int bit = 0; bit < 8; ++bit) {
            const bool lsb = (crc & 1U) != 0;
            crc = static_cast<std::uint16_t>(crc >> 1U);
            if (lsb) {
                crc ^= 0xA001;
            }
        }
    }
    return crc;
}

}  // namespace gyrocal::protocol
