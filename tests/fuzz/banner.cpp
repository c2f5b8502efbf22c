// Fuzz target: the version banner, control::parse_banner, on one line as a client of the
// control API reads it first from gyrocald (gyrocal's side of the socket; banner.hpp). Its
// errors are values (Errc::protocol), so nothing is caught. A banner that parses must encode
// back to a line that parses as the same version.

#include "gyrocal/control/banner.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::control;
    const auto parsed = parse_banner(gyrocal::fuzz::as_text(data, size));
    if (!parsed) {
        GYROCAL_FUZZ_CHECK(!parsed.error().message.empty());
        return 0;
    }
    const Version& version = parsed.value();
    GYROCAL_FUZZ_CHECK(version.proto_major >= 0 && version.proto_minor >= 0);
    const std::string line = encode_banner(version);
    GYROCAL_FUZZ_CHECK(!line.empty() && line.find('\n') == line.size() - 1);
    const auto again = parse_banner(line);
    GYROCAL_FUZZ_CHECK(again && again.value() == version);
    return 0;
}
