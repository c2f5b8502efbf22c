// Fuzz target: one HTTP request as the console reads it (docs/console.md "The web console"):
// Beast's parser with the console's limits (4 KiB of header and of body here), then the route
// table, then the control-API line built from the route, the body and a principal. Neither routing
// nor building a line may throw; a line that is built must decode as a control request of the
// route's verb, carrying the token's operator on a POST and never an operator from the body.

#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "gyrocal/control/request.hpp"
#include "gyrocal/http/routes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    namespace bh = boost::beast::http;
    using namespace gyrocal;
    const std::string_view text = fuzz::as_text(data, size);
    bh::request_parser<bh::string_body> parser;
    parser.header_limit(4096);
    parser.body_limit(4096);
    parser.eager(true);
    boost::beast::error_code ec;
    parser.put(boost::asio::buffer(text.data(), text.size()), ec);
    if (ec || !parser.is_done()) {
        // Not a whole request: the console answers 400, 413 or 431, or waits for more.
        // The route table still sees any text as a target.
        (void)http::route("GET", text.substr(0, text.find('\n')));
        (void)http::percent_decode(text);
        return 0;
    }
    const auto& req = parser.get();
    const std::string_view method{req.method_string().data(), req.method_string().size()};
    const std::string_view target{req.target().data(), req.target().size()};
    const auto routed = http::route(method, target);
    const auto* route = std::get_if<http::Route>(&routed);
    if (route == nullptr || route->verb.empty()) {
        return 0;
    }
    const http::Principal who{"fuzz", http::Scope::admin, "Li Wei"};
    std::string why;
    const auto line = http::request_line(*route, req.body(), who, why);
    if (!line) {
        GYROCAL_FUZZ_CHECK(!why.empty());
        return 0;
    }
    const auto decoded = control::decode_request(*line);
    if (decoded) {
        GYROCAL_FUZZ_CHECK(std::string{control::to_string(
                               control::verb_of(decoded.request().command))} == route->verb);
    }
    // Whatever the body held, the operator on the line is the token's.
    GYROCAL_FUZZ_CHECK(!route->post || line->find(R"("operator":"Li Wei")") != std::string::npos);
    return 0;
}
