#include "gyrocal/api/protocol/serial_gyro.hpp"

#include <stdexcept>
#include <string>

#include "gyrocal/api/hex.hpp"

namespace gyrocal::protocol {

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
    std::uint16_t crc = 0xFFFF;
    for (const std::uint8_t byte : bytes) {
        crc = static_cast<std::uint16_t>(crc ^ (byte << 8U));
        for (int bit = 0; bit < 8; ++bit) {
            const bool msb = (crc & 0x8000U) != 0;
            crc = static_cast<std::uint16_t>(crc << 1U);
            if (msb) {
                crc = static_cast<std::uint16_t>(crc ^ 0x1021U);
            }
        }
    }
    return crc;
}

std::vector<std::uint8_t> encode_frame(const SerialFrame& frame) {
    if (frame.payload.size() > 255) {
        throw std::invalid_argument("serial gyro frame payload of " +
                                    std::to_string(frame.payload.size()) + " bytes exceeds 255");
    }
    std::vector<std::uint8_t> bytes;
    bytes.reserve(frame.payload.size() + kSerialOverhead);
    bytes.push_back(kSerialSync0);
    bytes.push_back(kSerialSync1);
    bytes.push_back(frame.type);
    bytes.push_back(static_cast<std::uint8_t>(frame.payload.size()));
    bytes.insert(bytes.end(), frame.payload.begin(), frame.payload.end());
    const std::uint16_t crc = crc16_ccitt(std::span(bytes).subspan(2));
    bytes.push_back(static_cast<std::uint8_t>(crc));
    bytes.push_back(static_cast<std::uint8_t>(crc >> 8U));
    return bytes;
}

namespace {

// Little-endian field writer and reader over a payload.
void put_le(std::vector<std::uint8_t>& out, std::uint64_t v, std::size_t bytes) {
    for (std::size_t i = 0; i < bytes; ++i) {
        out.push_back(static_cast<std::uint8_t>(v >> (8U * i)));
    }
}

std::uint64_t get_le(const std::vector<std::uint8_t>& in, std::size_t offset, std::size_t bytes) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i) {
        v |= std::uint64_t{in[offset + i]} << (8U * i);
    }
    return v;
}

std::string type_text(std::uint8_t type) {
    return "0x" + hex_byte(type, HexCase::upper);
}

Error shape_error(const SerialFrame& frame, SerialType expected, std::size_t payload) {
    return make_error(Errc::protocol,
                      "expected a frame of type " + type_text(static_cast<std::uint8_t>(expected)) +
                          " with " + std::to_string(payload) + " payload bytes, got type " +
                          type_text(frame.type) + " with " + std::to_string(frame.payload.size()));
}

bool has_shape(const SerialFrame& frame, SerialType type, std::size_t payload) {
    return frame.type == static_cast<std::uint8_t>(type) && frame.payload.size() == payload;
}

SerialFrame u16_frame(SerialType type, std::uint16_t v) {
    SerialFrame f{static_cast<std::uint8_t>(type), {}};
    put_le(f.payload, v, 2);
    return f;
}

}  // namespace

SerialFrame encode_sample(const SerialGyroSample& sample) {
    SerialFrame f{static_cast<std::uint8_t>(SerialType::sample), {}};
    f.payload.reserve(kSerialSamplePayload);
    put_le(f.payload, sample.counter, 4);
    put_le(f.payload, sample.sequence, 2);
    put_le(f.payload, sample.status, 1);
    put_le(f.payload, sample.trigger_id, 2);
    put_le(f.payload, static_cast<std::uint64_t>(sample.angle_ndeg), 8);
    return f;
}

Result<SerialGyroSample> decode_sample(const SerialFrame& frame) {
    if (!has_shape(frame, SerialType::sample, kSerialSamplePayload)) {
        return shape_error(frame, SerialType::sample, kSerialSamplePayload);
    }
    SerialGyroSample s;
    s.counter = static_cast<std::uint32_t>(get_le(frame.payload, 0, 4));
    s.sequence = static_cast<std::uint16_t>(get_le(frame.payload, 4, 2));
    s.status = frame.payload[6];
    s.trigger_id = static_cast<std::uint16_t>(get_le(frame.payload, 7, 2));
    s.angle_ndeg = static_cast<std::int64_t>(get_le(frame.payload, 9, 8));
    return s;
}

SerialFrame encode_zero() {
    return {static_cast<std::uint8_t>(SerialType::zero), {}};
}

SerialFrame encode_trigger(std::uint16_t trigger_id) {
    return u16_frame(SerialType::trigger, trigger_id);
}

SerialFrame encode_stream_start(std::uint16_t rate_hz) {
    return u16_frame(SerialType::stream_start, rate_hz);
}

SerialFrame encode_stream_stop() {
    return {static_cast<std::uint8_t>(SerialType::stream_stop), {}};
}

Result<std::uint16_t> decode_u16_argument(const SerialFrame& frame, SerialType expected) {
    if (!has_shape(frame, expected, 2)) {
        return shape_error(frame, expected, 2);
    }
    return static_cast<std::uint16_t>(get_le(frame.payload, 0, 2));
}

SerialFrame encode_ack(const SerialAck& ack) {
    return {static_cast<std::uint8_t>(SerialType::ack), {ack.type, ack.result}};
}

Result<SerialAck> decode_ack(const SerialFrame& frame) {
    if (!has_shape(frame, SerialType::ack, 2)) {
        return shape_error(frame, SerialType::ack, 2);
    }
    return SerialAck{frame.payload[0], frame.payload[1]};
}

std::vector<SerialFrame> SerialFramer::push(std::span<const std::uint8_t> bytes) {
    buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
    std::vector<SerialFrame> frames;
    std::size_t pos = 0;  // start of the unconsumed bytes
    while (pos < buffer_.size()) {
        if (buffer_[pos] != kSerialSync0) {
            ++garbage_bytes_;
            ++pos;
            continue;
        }
        if (pos + 1 == buffer_.size()) {
            break;  // a lone 0xA5 at the end may start a header: wait for the next byte
        }
        if (buffer_[pos + 1] != kSerialSync1) {
            ++garbage_bytes_;
            ++pos;
            continue;
        }
        if (buffer_.size() - pos < 4) {
            break;  // header found, type and len not yet here
        }
        const std::size_t len = buffer_[pos + 3];
        const std::size_t total = len + kSerialOverhead;
        if (buffer_.size() - pos < total) {
            break;
        }
        const auto body = std::span(buffer_).subspan(pos + 2, len + 2);  // type, len, payload
        const auto crc =
            static_cast<std::uint16_t>(buffer_[pos + 4 + len] | (buffer_[pos + 5 + len] << 8U));
        if (crc16_ccitt(body) != crc) {
            ++bad_checksums_;
            pos += 2;  // resume the hunt at the type byte
            continue;
        }
        const auto payload_begin = buffer_.begin() + static_cast<std::ptrdiff_t>(pos + 4);
        frames.push_back(
            SerialFrame{buffer_[pos + 2],
                        std::vector<std::uint8_t>(
                            payload_begin, payload_begin + static_cast<std::ptrdiff_t>(len))});
        pos += total;
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(pos));
    return frames;
}

}  // namespace gyrocal::protocol
