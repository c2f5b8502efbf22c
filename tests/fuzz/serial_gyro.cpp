// Fuzz target: the gyro DAQ's serial framing (protocol::SerialFramer) and its payload
// decoders. The input is a byte stream, pushed once whole and once in chunks: both must find
// the same frames and count the same garbage and bad checksums. Every frame found, and one
// frame made of the input directly (type = first byte, so the decoders see payloads the CRC
// would rarely let through), goes through each decoder; what decodes must encode back to the
// same frame. Errors are Results and encode_frame's invalid_argument is only for payloads
// over 255 bytes, which the framer cannot produce, so nothing is caught.

#include "gyrocal/api/protocol/serial_gyro.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz_support.hpp"

namespace {

using namespace gyrocal::protocol;

void check_decoders(const SerialFrame& frame) {
    if (const auto sample = decode_sample(frame)) {
        GYROCAL_FUZZ_CHECK(encode_sample(sample.value()) == frame);
    }
    for (const SerialType type : {SerialType::trigger, SerialType::stream_start}) {
        if (const auto arg = decode_u16_argument(frame, type)) {
            const SerialFrame again = type == SerialType::trigger
                                          ? encode_trigger(arg.value())
                                          : encode_stream_start(arg.value());
            GYROCAL_FUZZ_CHECK(again == frame);
        }
    }
    if (const auto ack = decode_ack(frame)) {
        GYROCAL_FUZZ_CHECK(encode_ack(ack.value()) == frame);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> stream{data, size};

    SerialFramer whole;
    const auto frames = whole.push(stream);

    SerialFramer pieces;
    gyrocal::fuzz::Splitter splitter{gyrocal::fuzz::as_text(data, size)};
    std::vector<SerialFrame> in_pieces;
    for (auto rest = stream; !rest.empty();) {
        const std::size_t chunk = splitter.next(rest.size());
        for (auto& frame : pieces.push(rest.first(chunk))) {
            in_pieces.push_back(std::move(frame));
        }
        rest = rest.subspan(chunk);
    }
    GYROCAL_FUZZ_CHECK(in_pieces == frames);
    GYROCAL_FUZZ_CHECK(pieces.garbage_bytes() == whole.garbage_bytes());
    GYROCAL_FUZZ_CHECK(pieces.bad_checksums() == whole.bad_checksums());

    for (const auto& frame : frames) {
        GYROCAL_FUZZ_CHECK(frame.payload.size() <= 255);
        // A frame found encodes to bytes that frame it again, alone.
        SerialFramer again;
        GYROCAL_FUZZ_CHECK(again.push(encode_frame(frame)) == std::vector<SerialFrame>{frame});
        GYROCAL_FUZZ_CHECK(again.garbage_bytes() == 0 && again.bad_checksums() == 0);
        check_decoders(frame);
    }
    if (size > 0) {
        const auto payload = stream.subspan(1, std::min<std::size_t>(size - 1, 255));
        check_decoders(SerialFrame{data[0], {payload.begin(), payload.end()}});
    }
    return 0;
}
