// Fuzz target: Modbus register maps (protocol::parse_register_map) and the value codec
// (decode_field / encode_field) on the registers of a map that loads. The input is the map's
// YAML, optionally followed by a line "..." (YAML's end of document) and a register image:
// bytes 2a and 2a+1 are register a, big-endian as Modbus sends it; registers past the image
// read 0. InputError is the loader's documented error channel and is caught; encode_field
// reports errors as Results. decode_field's invalid_argument is for a wrong number of words,
// which this target never passes, so it is not caught.

#include "gyrocal/api/protocol/register_map.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"

namespace {

using namespace gyrocal::protocol;

constexpr std::string_view kImageMarker = "\n...\n";

bool is_integer(RegisterType type) {
    return type != RegisterType::float32 && type != RegisterType::float64;
}

void check_map(const RegisterMap& map) {
    GYROCAL_FUZZ_CHECK(!map.name.empty());
    std::set<std::string> names;
    for (const auto& f : map.fields) {
        GYROCAL_FUZZ_CHECK(!f.name.empty() && names.insert(f.name).second);
        GYROCAL_FUZZ_CHECK(f.address >= 0 && f.end_address() <= 65536);
        GYROCAL_FUZZ_CHECK(std::isfinite(f.scale) && f.scale != 0.0);
        for (const auto& other : map.fields) {
            GYROCAL_FUZZ_CHECK(&other == &f || f.address >= other.end_address() ||
                               other.address >= f.end_address());
        }
    }
}

void check_field(const RegisterField& f, std::string_view image) {
    const std::size_t base = 2 * static_cast<std::size_t>(f.address);
    const auto byte = [&](std::size_t k) -> std::uint16_t {
        return static_cast<std::uint16_t>(k < image.size() ? static_cast<unsigned char>(image[k])
                                                           : 0U);
    };
    std::vector<std::uint16_t> words(word_count(f.type));
    for (std::size_t i = 0; i < words.size(); ++i) {
        words[i] = static_cast<std::uint16_t>((byte(base + 2 * i) << 8U) | byte(base + 2 * i + 1));
    }
    const double value = decode_field(f, words);

    // With scale 1 the codec is exact: an integer reads back as the same words, and so does a
    // float that is not NaN (a NaN's payload may change in float32 → double → float32).
    std::vector<std::uint16_t> back(words.size());
    const auto encoded = encode_field(f, value, back);
    if (f.scale == 1.0 && !std::isnan(value)) {
        GYROCAL_FUZZ_CHECK(encoded.ok() == std::isfinite(value));
        GYROCAL_FUZZ_CHECK(!encoded.ok() || back == words);
    }

    // Eight image bytes from the field's address read as a double give the encoder arbitrary
    // values, huge and tiny ones, whatever the field's width.
    std::uint64_t bits = 0;
    for (std::size_t k = 0; k < 8; ++k) {
        bits = (bits << 8U) | byte(base + k);
    }
    double arbitrary = 0.0;
    std::memcpy(&arbitrary, &bits, sizeof arbitrary);
    std::vector<std::uint16_t> out(words.size());
    if (encode_field(f, arbitrary, out) && f.scale == 1.0 && is_integer(f.type)) {
        GYROCAL_FUZZ_CHECK(decode_field(f, out) == std::round(arbitrary));
    }
    // A wrong number of words is an error, not a write past the span.
    std::vector<std::uint16_t> wrong(words.size() + 1);
    GYROCAL_FUZZ_CHECK(!encode_field(f, 1.0, wrong).ok());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view input = gyrocal::fuzz::as_text(data, size);
    const auto marker = input.find(kImageMarker);
    const std::string_view yaml = input.substr(0, marker);
    const std::string_view image = marker == std::string_view::npos
                                       ? std::string_view{}
                                       : input.substr(marker + kImageMarker.size());
    RegisterMap map;
    try {
        map = parse_register_map(yaml, "fuzz.yaml");
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
        return 0;
    }
    check_map(map);
    for (const auto& f : map.fields) {
        check_field(f, image);
    }
    return 0;
}
