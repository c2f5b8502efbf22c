// Fuzz target: the control API's request decoder (control::decode_request) on one line, as
// LineAssembler yields it. The header promises that decoding never throws (every way a line
// can be wrong is a RequestError), so nothing is caught here. A request that decodes must
// come back unchanged through encode_request(), and an error must encode to a reply line.

#include "gyrocal/control/request.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "gyrocal/control/reply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::control;
    const std::string_view line = gyrocal::fuzz::as_text(data, size);
    const DecodedRequest decoded = decode_request(line);
    if (!decoded) {
        const RequestError& error = decoded.error();
        GYROCAL_FUZZ_CHECK(!error.id.is_structured());
        const std::string reply = encode_error(error);
        GYROCAL_FUZZ_CHECK(!reply.empty() && reply.back() == '\n');
        GYROCAL_FUZZ_CHECK(reply.find('\n') == reply.size() - 1);
        return 0;
    }
    const Request& request = decoded.request();
    GYROCAL_FUZZ_CHECK(!request.id.is_structured() && !request.id.is_binary());
    const std::string encoded = encode_request(request);
    GYROCAL_FUZZ_CHECK(!encoded.empty() && encoded.find('\n') == encoded.size() - 1);
    const DecodedRequest again =
        decode_request(std::string_view{encoded}.substr(0, encoded.size() - 1));
    GYROCAL_FUZZ_CHECK(again.ok());
    GYROCAL_FUZZ_CHECK(again.request().id == request.id);
    GYROCAL_FUZZ_CHECK(again.request().command == request.command);
    return 0;
}
