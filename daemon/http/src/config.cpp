#include "gyrocal/http/config.hpp"

#include <algorithm>
#include <boost/asio/ip/network_v4.hpp>
#include <boost/asio/ip/network_v6.hpp>
#include <cctype>
#include <charconv>

namespace gyrocal::http {

std::optional<ListenAddress> parse_listen(std::string_view text, std::string& why) {
    ListenAddress a;
    std::string_view port;
    if (!text.empty() && text.front() == '[') {
        const std::size_t close = text.find(']');
        if (close == std::string_view::npos || close + 1 >= text.size() || text[close + 1] != ':') {
            why = "expected [IPv6]:PORT";
            return std::nullopt;
        }
        a.host = std::string{text.substr(1, close - 1)};
        port = text.substr(close + 2);
    } else {
        const std::size_t colon = text.rfind(':');
        if (colon == std::string_view::npos || text.find(':') != colon) {
            why = "expected HOST:PORT (an IPv6 address in brackets: [::1]:8470)";
            return std::nullopt;
        }
        a.host = std::string{text.substr(0, colon)};
        port = text.substr(colon + 1);
    }
    if (a.host.empty()) {
        why = "the host is empty (0.0.0.0 listens on every IPv4 address)";
        return std::nullopt;
    }
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
    if (port.empty() || ec != std::errc{} || end != port.data() + port.size() || value > 65535) {
        why = "the port must be a number from 0 to 65535";
        return std::nullopt;
    }
    a.port = static_cast<std::uint16_t>(value);
    return a;
}

bool valid_network(std::string_view text, std::string& why) {
    const std::string s{text};
    // Boost reads the prefix with atoi, whose int wraps: "0.0.0.0/4294967296" passed as
    // 0.0.0.0/0, and the listener, reading it again, allowed every address (the daemon_config
    // fuzz target checks each accepted prefix). A prefix is 1 to 3 digits, so it is the number
    // written; Boost then bounds it by the family's 32 or 128.
    const std::size_t slash = s.find('/');
    const std::string_view prefix =
        slash == std::string::npos ? std::string_view{} : std::string_view{s}.substr(slash + 1);
    if (prefix.empty() || prefix.size() > 3 ||
        !std::all_of(prefix.begin(), prefix.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; })) {
        why =
            "expected ADDRESS/PREFIX, the prefix 0 to 32 (IPv4) or 128 (IPv6), e.g. "
            "10.1.2.0/24 or fd00::/8";
        return false;
    }
    boost::system::error_code ec;
    if (s.find(':') != std::string::npos) {
        const auto n = boost::asio::ip::make_network_v6(s, ec);
        if (!ec && n.network() != n.address()) {
            why = "its host bits are not zero (the network is " + n.canonical().to_string() + ")";
            return false;
        }
    } else {
        const auto n = boost::asio::ip::make_network_v4(s, ec);
        if (!ec && n.network() != n.address()) {
            why = "its host bits are not zero (the network is " + n.canonical().to_string() + ")";
            return false;
        }
    }
    if (ec) {
        why = "expected ADDRESS/PREFIX, e.g. 10.1.2.0/24 or fd00::/8";
        return false;
    }
    return true;
}

}  // namespace gyrocal::http
