#pragma once
// gyrocald.yaml `http:` (docs/console.md "The web console"): where the console listens, its TLS
// files, and what one client may hold. Off unless the key is given.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal::http {

struct TlsFiles {
    std::filesystem::path cert;  // PEM certificate chain
    std::filesystem::path key;   // PEM private key
};

struct HttpConfig {
    std::string host = "127.0.0.1";  // an address, never a name: what is bound is what is said
    std::uint16_t port = 8470;       // 0: any free port (the log says which)
    std::optional<TlsFiles> tls;
    // The clients it serves, as networks ("127.0.0.0/8", "10.1.2.0/24", "::1/128"); any other
    // connection is closed unanswered. Localhost unless the configuration asks for more.
    std::vector<std::string> allow{"127.0.0.0/8", "::1/128"};
    // No one client, token or stream can take the console (issue 30 item 6): each has a limit
    // below the total, a slow header costs `header_s`, and past the total a client waiting for
    // its header is the first to go. /healthz and /metrics have `reserved_connections` of
    // their own beyond the total.
    std::size_t max_connections = 32;            // all clients together
    std::size_t max_connections_per_client = 8;  // per remote address
    std::size_t max_connections_per_token = 16;  // open connections that authenticated as one token
    std::size_t max_streams = 16;                // event streams, all clients together
    std::size_t max_streams_per_client = 4;      // per remote address
    std::size_t max_streams_per_token = 4;
    std::size_t reserved_connections = 2;  // beyond max_connections, for /healthz and /metrics only
    double header_s = 5.0;  // a request's header must be whole this long after its first byte
    std::size_t max_request_bytes = 64U << 10U;  // the header, and the body, each: past it 431/413
    std::size_t max_header_fields = 64;          // past it 431
    double idle_s = 30.0;  // a connection silent this long is closed (not SSE)
    std::size_t subscriber_queue_bytes = 1U << 20U;  // an event stream further behind is dropped
    double keepalive_s = 15.0;                       // an SSE comment line this often
};

// "127.0.0.1:8470", "[::1]:8470", "0.0.0.0:0": the host (brackets removed) and port, or the
// reason it is not one.
struct ListenAddress {
    std::string host;
    std::uint16_t port = 0;
};
std::optional<ListenAddress> parse_listen(std::string_view text, std::string& why);

// Whether `text` is a network ADDRESS/PREFIX (IPv4 or IPv6, the host bits zero); the reason if
// not.
bool valid_network(std::string_view text, std::string& why);

}  // namespace gyrocal::http
