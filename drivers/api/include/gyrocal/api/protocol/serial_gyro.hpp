#pragma once
// The framed serial protocol of the gyro data-acquisition module (its RS-422 port):
//
//   0xA5 0x5A  type u8  len u8  payload[len]  crc16 (low byte first)
//
// The CRC is CRC-16/CCITT-FALSE over type, len and payload. All multi-byte fields are
// little-endian. Framing (SerialFramer, finding frames in a byte stream) is separate from
// decoding (encode_* / decode_*, one frame's payload), as in gpsd. Shared by the simulated DAQ
// and the serial gyro driver.
//
// Types and payloads:
//   0x01 sample        DAQ -> host  counter u32, sequence u16, status u8 (kStatus* bits),
//                                   trigger id u16, angle_ndeg i64: 17 bytes
//   0x10 zero          host -> DAQ  none
//   0x11 trigger       host -> DAQ  trigger id u16; the DAQ answers with a latched sample
//   0x12 stream start  host -> DAQ  rate in Hz u16
//   0x13 stream stop   host -> DAQ  none
//   0x20 ack           DAQ -> host  type acknowledged u8, result u8 (0 ok)

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/api/result.hpp"

namespace gyrocal::protocol {

inline constexpr std::uint8_t kSerialSync0 = 0xA5;
inline constexpr std::uint8_t kSerialSync1 = 0x5A;
inline constexpr std::size_t kSerialOverhead = 6;  // sync ×2, type, len, crc ×2
inline constexpr std::size_t kSerialSamplePayload = 17;

enum class SerialType : std::uint8_t {
    sample = 0x01,
    zero = 0x10,
    trigger = 0x11,
    stream_start = 0x12,
    stream_stop = 0x13,
    ack = 0x20,
};

// CRC-16/CCITT-FALSE: polynomial 0x1021, init 0xFFFF, no reflection, no final xor. Check value
// for "123456789" is 0x29B1.
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes);

struct SerialFrame {
    std::uint8_t type = 0;
    std::vector<std::uint8_t> payload;

    bool operator==(const SerialFrame&) const = default;
};

// The frame's bytes, header to CRC. A payload over 255 bytes cannot be framed: that is a
// programming error, std::invalid_argument.
std::vector<std::uint8_t> encode_frame(const SerialFrame& frame);

struct SerialGyroSample {
    std::uint32_t counter = 0;
    std::uint16_t sequence = 0;
    std::uint8_t status = 0;  // kStatus* bits
    std::uint16_t trigger_id = 0;
    std::int64_t angle_ndeg = 0;  // nano-degrees

    bool operator==(const SerialGyroSample&) const = default;
};

SerialFrame encode_sample(const SerialGyroSample& sample);
// Errc::protocol unless the type is 0x01 and the payload 17 bytes.
Result<SerialGyroSample> decode_sample(const SerialFrame& frame);

// Commands and their acknowledgement.
SerialFrame encode_zero();
SerialFrame encode_trigger(std::uint16_t trigger_id);
SerialFrame encode_stream_start(std::uint16_t rate_hz);
SerialFrame encode_stream_stop();
// The u16 argument of a trigger or stream start frame of type `expected`; Errc::protocol for
// another type or a payload that is not 2 bytes.
Result<std::uint16_t> decode_u16_argument(const SerialFrame& frame, SerialType expected);

struct SerialAck {
    std::uint8_t type = 0;    // the type acknowledged
    std::uint8_t result = 0;  // 0 ok, nonzero an error code

    bool operator==(const SerialAck&) const = default;
};
SerialFrame encode_ack(const SerialAck& ack);
// Errc::protocol unless the type is 0x20 and the payload 2 bytes.
Result<SerialAck> decode_ack(const SerialFrame& frame);

// Finds frames in a byte stream fed in pieces of any size. Bytes that are not part of a frame
// are skipped while hunting for 0xA5 0x5A and counted in garbage_bytes(). A frame whose CRC
// does not match is dropped, counted in bad_checksums(), and the hunt resumes at the byte
// after its 0xA5 0x5A (its type byte), so a good frame hidden inside the bad one's bytes is
// still found. Owned by one reader thread; not thread-safe.
class SerialFramer {
  public:
    // Returns every frame completed by `bytes`, in order; a partial frame is kept.
    std::vector<SerialFrame> push(std::span<const std::uint8_t> bytes);

    std::uint64_t garbage_bytes() const { return garbage_bytes_; }
    std::uint64_t bad_checksums() const { return bad_checksums_; }

  private:
    std::vector<std::uint8_t> buffer_;
    std::uint64_t garbage_bytes_ = 0;
    std::uint64_t bad_checksums_ = 0;
};

}  // namespace gyrocal::protocol
