#include "gyrocal/api/protocol/serial_gyro.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal::protocol {
namespace {

using Bytes = std::vector<std::uint8_t>;

// Golden CRCs: CRC-16/CCITT-FALSE of type, len and payload, computed independently of this
// code with Python's binascii.crc_hqx(body, 0xFFFF) (the same polynomial 0x1021, unreflected,
// no final xor) and sent low byte first:
//   zero          body 10 00                -> 0x1E7C -> 7C 1E
//   stream stop   body 13 00                -> 0x4B2F -> 2F 4B
//   trigger 0x1234 body 11 02 34 12         -> 0x7C91 -> 91 7C
//   stream 100 Hz body 12 02 64 00          -> 0xDB81 -> 81 DB
//   ack zero ok   body 20 02 10 00          -> 0xDE9D -> 9D DE
//   the sample of GoldenSample              -> 0x3BDF -> DF 3B
const Bytes kZero{0xA5, 0x5A, 0x10, 0x00, 0x7C, 0x1E};
const Bytes kStop{0xA5, 0x5A, 0x13, 0x00, 0x2F, 0x4B};
const Bytes kTrigger{0xA5, 0x5A, 0x11, 0x02, 0x34, 0x12, 0x91, 0x7C};

Bytes cat(std::initializer_list<Bytes> parts) {
    Bytes out;
    for (const auto& p : parts) {
        out.insert(out.end(), p.begin(), p.end());
    }
    return out;
}

TEST(Crc16Ccitt, CheckValue) {
    // The catalogue check value of CRC-16/CCITT-FALSE over ASCII "123456789".
    const std::string check = "123456789";
    EXPECT_EQ(
        crc16_ccitt(std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())),
        0x29B1);
    EXPECT_EQ(crc16_ccitt({}), 0xFFFF);  // no bytes: the initial value
}

TEST(SerialGyro, GoldenCommandFrames) {
    EXPECT_EQ(encode_frame(encode_zero()), kZero);
    EXPECT_EQ(encode_frame(encode_stream_stop()), kStop);
    EXPECT_EQ(encode_frame(encode_trigger(0x1234)), kTrigger);
    EXPECT_EQ(encode_frame(encode_stream_start(100)),
              (Bytes{0xA5, 0x5A, 0x12, 0x02, 0x64, 0x00, 0x81, 0xDB}));
    EXPECT_EQ(encode_frame(encode_ack({0x10, 0x00})),
              (Bytes{0xA5, 0x5A, 0x20, 0x02, 0x10, 0x00, 0x9D, 0xDE}));
}

TEST(SerialGyro, GoldenSample) {
    SerialGyroSample s;
    s.counter = 0x12345678;
    s.sequence = 0x0102;
    s.status = kStatusLatched | kStatusStreaming;  // 0x03
    s.trigger_id = 0xBEEF;
    s.angle_ndeg = 360'000'000'000;                                       // 0x53D1AC1000
    const Bytes expected{0xA5, 0x5A, 0x01, 0x11,                          // header, type, 17
                         0x78, 0x56, 0x34, 0x12,                          // counter
                         0x02, 0x01,                                      // sequence
                         0x03,                                            // status
                         0xEF, 0xBE,                                      // trigger id
                         0x00, 0x10, 0xAC, 0xD1, 0x53, 0x00, 0x00, 0x00,  // angle
                         0xDF, 0x3B};                                     // CRC
    const SerialFrame frame = encode_sample(s);
    EXPECT_EQ(frame.type, 0x01);
    EXPECT_EQ(frame.payload.size(), 17U);
    EXPECT_EQ(encode_frame(frame), expected);
    const auto back = decode_sample(frame);
    ASSERT_TRUE(back.ok()) << back.error().describe();
    EXPECT_EQ(back.value(), s);
}

TEST(SerialGyro, NegativeAngleRoundTrip) {
    SerialGyroSample s;
    s.counter = 7;
    s.sequence = 8;
    s.status = kStatusFault | kStatusLatched;  // 0x81
    s.trigger_id = 9;
    // -1.5e9 = 0xFFFFFFFFA697D100 in 64 bits (see the CAN test for the working).
    s.angle_ndeg = -1'500'000'000;
    const auto frame = encode_sample(s);
    const Bytes angle(frame.payload.begin() + 9, frame.payload.end());
    EXPECT_EQ(angle, (Bytes{0x00, 0xD1, 0x97, 0xA6, 0xFF, 0xFF, 0xFF, 0xFF}));
    const auto back = decode_sample(frame);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(back.value(), s);
}

TEST(SerialGyro, DecodersCheckTypeAndLength) {
    auto frame = encode_sample(SerialGyroSample{});
    frame.payload.pop_back();  // 16 bytes
    auto r = decode_sample(frame);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, Errc::protocol);
    EXPECT_FALSE(decode_sample(encode_zero()).ok());

    const auto trigger = decode_u16_argument(encode_trigger(0x1234), SerialType::trigger);
    ASSERT_TRUE(trigger.ok());
    EXPECT_EQ(trigger.value(), 0x1234);
    EXPECT_EQ(decode_u16_argument(encode_stream_start(500), SerialType::stream_start).value(), 500);
    EXPECT_FALSE(decode_u16_argument(encode_trigger(1), SerialType::stream_start).ok());
    EXPECT_FALSE(decode_u16_argument(encode_zero(), SerialType::zero).ok());

    const auto ack = decode_ack(encode_ack({0x12, 0x02}));
    ASSERT_TRUE(ack.ok());
    EXPECT_EQ(ack.value(), (SerialAck{0x12, 0x02}));
    EXPECT_FALSE(decode_ack(encode_zero()).ok());
}

TEST(SerialGyro, PayloadOver255BytesIsAProgrammingError) {
    SerialFrame big{0x01, Bytes(256, 0)};
    EXPECT_THROW((void)encode_frame(big), std::invalid_argument);
    big.payload.resize(255);
    EXPECT_EQ(encode_frame(big).size(), 255U + 6U);
}

// ---- the framer ----

TEST(SerialFramer, WholeFramesInOnePush) {
    SerialFramer framer;
    const auto frames = framer.push(cat({kZero, kTrigger, kStop}));
    ASSERT_EQ(frames.size(), 3U);
    EXPECT_EQ(frames[0], encode_zero());
    EXPECT_EQ(frames[1], encode_trigger(0x1234));
    EXPECT_EQ(frames[2], encode_stream_stop());
    EXPECT_EQ(framer.garbage_bytes(), 0U);
    EXPECT_EQ(framer.bad_checksums(), 0U);
}

TEST(SerialFramer, ByteByByte) {
    SerialFramer framer;
    const Bytes stream = cat({kTrigger, kZero});
    std::vector<SerialFrame> frames;
    for (std::size_t i = 0; i < stream.size(); ++i) {
        const auto got = framer.push(std::span(&stream[i], 1));
        // Each frame completes with its last CRC byte: offsets 7 and 13.
        EXPECT_EQ(got.size(), (i == 7 || i == 13) ? 1U : 0U) << "at " << i;
        frames.insert(frames.end(), got.begin(), got.end());
    }
    ASSERT_EQ(frames.size(), 2U);
    EXPECT_EQ(frames[0], encode_trigger(0x1234));
    EXPECT_EQ(frames[1], encode_zero());
    EXPECT_EQ(framer.garbage_bytes(), 0U);
}

TEST(SerialFramer, SplitAcrossPushesOfAnySize) {
    const Bytes stream = cat({kZero, encode_frame(encode_sample(SerialGyroSample{})), kStop});
    for (std::size_t chunk = 1; chunk <= stream.size(); ++chunk) {
        SerialFramer framer;
        std::size_t count = 0;
        for (std::size_t i = 0; i < stream.size(); i += chunk) {
            count += framer.push(std::span(stream).subspan(i, std::min(chunk, stream.size() - i)))
                         .size();
        }
        EXPECT_EQ(count, 3U) << "chunk " << chunk;
        EXPECT_EQ(framer.garbage_bytes(), 0U) << "chunk " << chunk;
    }
}

TEST(SerialFramer, ResynchronisesAfterGarbage) {
    SerialFramer framer;
    // 00 and FF are not a header; the first A5 is followed by another A5, so it is garbage
    // too; the second A5 5A starts the frame. Three garbage bytes.
    const auto frames = framer.push(cat({{0x00, 0xFF, 0xA5}, kZero}));
    ASSERT_EQ(frames.size(), 1U);
    EXPECT_EQ(frames[0], encode_zero());
    EXPECT_EQ(framer.garbage_bytes(), 3U);
    // A5 followed by something else, then 5A alone: three more.
    EXPECT_EQ(framer.push(cat({{0xA5, 0x00, 0x5A}, kStop})).size(), 1U);
    EXPECT_EQ(framer.garbage_bytes(), 6U);
}

TEST(SerialFramer, ALoneHeaderByteAtTheEndWaits) {
    SerialFramer framer;
    EXPECT_TRUE(framer.push(Bytes{0x01, 0xA5}).empty());
    EXPECT_EQ(framer.garbage_bytes(), 1U);  // 0x01 only: the A5 may start a header
    const Bytes rest(kZero.begin() + 1, kZero.end());
    EXPECT_EQ(framer.push(rest).size(), 1U);
    EXPECT_EQ(framer.garbage_bytes(), 1U);
}

TEST(SerialFramer, DropsABadChecksumAndResyncsAfterItsHeader) {
    SerialFramer framer;
    Bytes bad = kZero;
    bad.back() ^= 0x01;  // CRC 7C 1F instead of 7C 1E
    const auto frames = framer.push(cat({bad, kStop}));
    ASSERT_EQ(frames.size(), 1U);
    EXPECT_EQ(frames[0], encode_stream_stop());
    EXPECT_EQ(framer.bad_checksums(), 1U);
    // After the rejected A5 5A, the hunt skips its type, len and CRC: 10 00 7C 1F.
    EXPECT_EQ(framer.garbage_bytes(), 4U);
}

TEST(SerialFramer, FindsAGoodFrameInsideABadOnesBytes) {
    // A corrupted header A5 5A 01 11 claims 17 payload bytes: 23 bytes in all, which swallow
    // the good zero frame (6 bytes) and 13 zero bytes. Its CRC bytes are 00 00; the CRC of
    // its body, 01 11 A5 5A 10 00 7C 1E 00 × 11, is not 0x0000 (binascii.crc_hqx gives
    // another value), so it is rejected, and the hunt from its type byte finds the zero frame.
    // Garbage: 01 11 before it and the 13 zero bytes after it.
    const Bytes stream = cat({{0xA5, 0x5A, 0x01, 0x11}, kZero, Bytes(13, 0x00)});
    ASSERT_EQ(stream.size(), 23U);
    for (const bool byte_by_byte : {false, true}) {
        SerialFramer framer;
        std::vector<SerialFrame> frames;
        if (byte_by_byte) {
            for (const auto b : stream) {
                const auto got = framer.push(std::span(&b, 1));
                frames.insert(frames.end(), got.begin(), got.end());
            }
        } else {
            frames = framer.push(stream);
        }
        ASSERT_EQ(frames.size(), 1U) << byte_by_byte;
        EXPECT_EQ(frames[0], encode_zero());
        EXPECT_EQ(framer.bad_checksums(), 1U);
        EXPECT_EQ(framer.garbage_bytes(), 15U);
    }
}

TEST(SerialFramer, LargestFrame) {
    SerialFrame big{0x7E, Bytes(255, 0xA5)};  // payload full of header bytes
    SerialFramer framer;
    const auto frames = framer.push(encode_frame(big));
    ASSERT_EQ(frames.size(), 1U);
    EXPECT_EQ(frames[0], big);
}

}  // namespace
}  // namespace gyrocal::protocol
