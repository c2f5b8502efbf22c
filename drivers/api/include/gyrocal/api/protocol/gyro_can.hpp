#pragma once
// The CAN protocol of the gyro data-acquisition module: which ids carry what, loaded from
// YAML so a site can move the module to other ids, and the codecs of every frame. Shared by
// the simulated DAQ (which serves it) and the CAN gyro driver (which speaks it).
//
// Frames (all standard 11-bit ids, multi-byte fields little-endian):
//   sample_id    DAQ -> host  frame A: counter u32 (only the low counter_bits meaningful),
//                             sequence u8, status u8, trigger id u16; len 8
//   angle_id     DAQ -> host  frame B: angle in nano-degrees as a 56-bit two's complement
//                             integer, sequence u8 (equal to frame A's); len 8
//   sync_id      host -> DAQ  trigger: trigger id u16; len 2. The DAQ latches a sample and
//                             answers with frames A and B carrying that id and kStatusLatched
//   command_id   host -> DAQ  command code u8, then its argument; len 1 or 3
//   reply_id     DAQ -> host  command code echoed u8, result u8 (0 ok); len 2
//   heartbeat_id DAQ -> host  status u8 (the kStatus* bits); len 1

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/protocol/can_frame.hpp"
#include "gyrocal/api/protocol/counter_unwrapper.hpp"
#include "gyrocal/api/protocol/gyro_status.hpp"
#include "gyrocal/api/result.hpp"

namespace gyrocal::protocol {

struct GyroCanLayout {
    std::uint32_t sample_id = 0x181;     // frame A: counter + sequence + status + trigger id
    std::uint32_t angle_id = 0x281;      // frame B: instrument angle
    std::uint32_t sync_id = 0x080;       // host -> DAQ: trigger (SYNC) carrying a trigger id
    std::uint32_t command_id = 0x601;    // host -> DAQ commands
    std::uint32_t reply_id = 0x581;      // DAQ -> host command replies
    std::uint32_t heartbeat_id = 0x701;  // DAQ status heartbeat
    int counter_bits = 32;               // 16 or 32: the counter wraps at 2^bits

    bool operator==(const GyroCanLayout&) const = default;
};

// Loads a flat mapping of the keys above (config/protocols/gyro-can.yaml is the default
// layout). Every key is optional and keeps its default when absent; ids are decimal or 0x hex.
// Throws InputError with file:line:column for: an unreadable file, YAML syntax, an unknown key,
// an id that is not an integer in [0, 0x7FF], two keys with the same id (naming both),
// counter_bits other than 16 or 32.
GyroCanLayout load_gyro_can_layout(const std::filesystem::path& path);
GyroCanLayout parse_gyro_can_layout(std::string_view yaml_text, const std::string& source_name);

// One gyro sample on the wire.
struct GyroSampleWire {
    std::uint32_t counter = 0;
    std::uint8_t sequence = 0;
    std::uint8_t status = 0;  // kStatus* bits
    std::uint16_t trigger_id = 0;
    std::int64_t angle_ndeg = 0;  // nano-degrees

    bool operator==(const GyroSampleWire&) const = default;
};

// The limits of a 56-bit two's complement angle: ±2^55 nano-degrees is about ±3.6e7 degrees,
// a hundred thousand turns.
inline constexpr std::int64_t kMaxAngleNdeg = (std::int64_t{1} << 55) - 1;
inline constexpr std::int64_t kMinAngleNdeg = -(std::int64_t{1} << 55);

// Frames A and B of one sample. Only the low counter_bits of the counter are sent (the
// counter wraps there anyway). An angle outside [kMinAngleNdeg, kMaxAngleNdeg] is not
// saturated, which would silently report a wrong angle, but refused with Errc::protocol.
Result<std::pair<CanFrame, CanFrame>> encode_sample(const GyroCanLayout& layout,
                                                    const GyroSampleWire& sample);

// Errc::protocol when a or b has the wrong id or a length other than 8, or their sequence
// numbers differ (A and B of different samples). The counter keeps only its low counter_bits.
Result<GyroSampleWire> decode_sample(const GyroCanLayout& layout, const CanFrame& a,
                                     const CanFrame& b);

// Host -> DAQ commands on command_id: data[0] = code, then the argument. zero, stream_stop
// and status have no argument (len 1); stream_start carries the rate in Hz, u16 LE (len 3).
enum class GyroCommand : std::uint8_t {
    zero = 0x01,
    stream_start = 0x02,
    stream_stop = 0x03,
    status = 0x04
};

std::string_view to_string(GyroCommand command);

// `arg` is sent only for stream_start and ignored otherwise.
CanFrame encode_command(const GyroCanLayout& layout, GyroCommand command, std::uint16_t arg = 0);
// The command and its argument (0 for commands without one). Errc::protocol for a wrong id,
// an unknown code, or a length other than the command's.
Result<std::pair<GyroCommand, std::uint16_t>> decode_command(const GyroCanLayout& layout,
                                                             const CanFrame& frame);

// DAQ -> host reply on reply_id: the code echoed and the result, 0 ok, nonzero an error code.
CanFrame encode_reply(const GyroCanLayout& layout, GyroCommand command, std::uint8_t result);
Result<std::pair<GyroCommand, std::uint8_t>> decode_reply(const GyroCanLayout& layout,
                                                          const CanFrame& frame);

// The trigger: sync_id, len 2, trigger id LE. decode_sync is nullopt for any other frame.
CanFrame encode_sync(const GyroCanLayout& layout, std::uint16_t trigger_id);
std::optional<std::uint16_t> decode_sync(const GyroCanLayout& layout, const CanFrame& frame);

// The heartbeat: heartbeat_id, len 1, the status bits. decode_heartbeat is nullopt for any
// other frame.
CanFrame encode_heartbeat(const GyroCanLayout& layout, std::uint8_t status);
std::optional<std::uint8_t> decode_heartbeat(const GyroCanLayout& layout, const CanFrame& frame);

}  // namespace gyrocal::protocol
