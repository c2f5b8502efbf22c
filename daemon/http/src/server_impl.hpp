#pragma once
// The console server's state, private to daemon/http: what http_server.cpp (the connections
// and the accept) and listener.cpp (listening, refusals, stopping) share.

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/ip/network_v4.hpp>
#include <boost/asio/ip/network_v6.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/http/http_server.hpp"

namespace gyrocal::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bh = beast::http;
using tcp = asio::ip::tcp;

// {"ok":false,"error":{"code":…,"message":…}}, the body of every refusal.
std::string error_body(std::string_view code, std::string_view message);

// Every connection, whatever its stream, as the server holds it: to close them all on stop,
// and to close the one that has waited longest for its request's header when the console is
// full (a client mid-header costs nothing to drop; one mid-request does).
struct ConnectionBase {
    virtual ~ConnectionBase() = default;
    virtual void close() = 0;
    // Since when it has been waiting for a request's header; nullopt while it serves one.
    [[nodiscard]] virtual std::optional<std::chrono::steady_clock::time_point> waiting_since()
        const = 0;
};

// What one connection holds of the console's limits (issue 30 item 6): its address, the token
// it authenticated as, whether it is an event stream, whether it sits in a reserved slot.
struct Slot {
    std::string peer;
    std::string token;  // empty until it authenticates
    bool stream = false;
    bool reserved = false;
};

struct HttpServer::Impl : std::enable_shared_from_this<Impl> {
    Impl(asio::io_context& context, HttpConfig c, Backend& b)
        : io(context), config(std::move(c)), backend(&b), acceptor(io), retry(io) {}

    void accept();
    // Gives back what the connection held; a connection evicted earlier gave it back then.
    void release(std::uint64_t id) {
        connections.erase(id);
        const auto it = slots.find(id);
        if (it == slots.end()) {
            return;
        }
        const Slot& slot = it->second;
        if (slot.reserved) {
            --reserved_open;
        } else {
            --open;
        }
        decrement(per_client, slot.peer);
        if (!slot.token.empty()) {
            decrement(per_token, slot.token);
        }
        if (slot.stream) {
            --streams;
            decrement(streams_per_client, slot.peer);
            decrement(streams_per_token, slot.token);
        }
        slots.erase(it);
    }
    static void decrement(std::map<std::string, std::size_t>& counts, const std::string& key) {
        if (const auto it = counts.find(key); it != counts.end() && --it->second == 0) {
            counts.erase(it);
        }
    }
    // Closes the general pool's connection that has waited longest for a header, if any, and
    // gives its share back at once: the new client takes its place.
    bool evict_one_waiting() {
        std::optional<std::chrono::steady_clock::time_point> oldest;
        std::uint64_t victim = 0;
        for (const auto& [id, weak] : connections) {
            const auto c = weak.lock();
            const auto slot = slots.find(id);
            if (!c || slot == slots.end() || slot->second.reserved) {
                continue;
            }
            if (const auto since = c->waiting_since(); since && (!oldest || *since < *oldest)) {
                oldest = since;
                victim = id;
            }
        }
        if (!oldest) {
            return false;
        }
        const auto c = connections[victim].lock();
        const std::string peer = slots[victim].peer;
        release(victim);
        connections.emplace(victim, c);  // still closed on stop until it ends
        ++evicted;
        spdlog::debug("http {}: closed while waiting for its header: the console is full", peer);
        c->close();
        return true;
    }
    // A token's share: false (and nothing counted) when it holds its limit already.
    bool take_token(std::uint64_t id, const std::string& token) {
        Slot& slot = slots.at(id);
        if (slot.token == token) {
            return true;
        }
        if (const auto it = per_token.find(token);
            it != per_token.end() && it->second >= config.max_connections_per_token) {
            return false;
        }
        ++per_token[token];
        if (!slot.token.empty()) {
            decrement(per_token, slot.token);
        }
        slot.token = token;
        return true;
    }
    // An event stream's share, or why not (the status and message of the refusal).
    std::optional<std::pair<unsigned, std::string>> take_stream(std::uint64_t id) {
        Slot& slot = slots.at(id);
        const auto count = [](const std::map<std::string, std::size_t>& m, const std::string& k) {
            const auto it = m.find(k);
            return it == m.end() ? std::size_t{0} : it->second;
        };
        if (streams >= config.max_streams) {
            return std::pair{503u, "the console has " + std::to_string(streams) +
                                       " event streams open, its limit; try again later"};
        }
        if (count(streams_per_client, slot.peer) >= config.max_streams_per_client) {
            return std::pair{429u, "this address has " +
                                       std::to_string(config.max_streams_per_client) +
                                       " event streams open, its limit"};
        }
        if (count(streams_per_token, slot.token) >= config.max_streams_per_token) {
            return std::pair{429u, "token " + slot.token + " has " +
                                       std::to_string(config.max_streams_per_token) +
                                       " event streams open, its limit"};
        }
        ++streams;
        ++streams_per_client[slot.peer];
        ++streams_per_token[slot.token];
        slot.stream = true;
        return std::nullopt;
    }
    [[nodiscard]] bool reserved(std::uint64_t id) const {
        const auto it = slots.find(id);
        return it != slots.end() && it->second.reserved;
    }
    // Writes a refusal, then half-closes and drains what the client still sends (at most a
    // second) before closing: closing with its request unread would reset the connection and
    // the client might never see the 503.
    void refuse(tcp::socket s, std::string text);

    asio::io_context& io;
    HttpConfig config;
    Backend* backend;  // null once stopped: a connection ending later asks nothing of it
    tcp::acceptor acceptor;
    asio::steady_timer retry;  // the back-off after a failed accept (out of descriptors)
    std::optional<asio::ssl::context> tls;
    std::vector<asio::ip::network_v4> allow_v4;  // config.allow, parsed at listen()
    std::vector<asio::ip::network_v6> allow_v6;
    bool allowed(asio::ip::address a) const {
        if (a.is_v6() && a.to_v6().is_v4_mapped()) {
            a = asio::ip::make_address_v4(asio::ip::v4_mapped, a.to_v6());
        }
        if (a.is_v4()) {
            const auto v4 = a.to_v4();
            return std::any_of(allow_v4.begin(), allow_v4.end(), [&](const auto& n) {
                return asio::ip::network_v4(v4, n.prefix_length()).canonical() == n;
            });
        }
        const auto v6 = a.to_v6();
        return std::any_of(allow_v6.begin(), allow_v6.end(), [&](const auto& n) {
            return asio::ip::network_v6(v6, n.prefix_length()).canonical() == n;
        });
    }
    std::uint16_t port = 0;
    std::size_t open = 0;                           // in the general pool
    std::size_t reserved_open = 0;                  // in the slots kept for /healthz and /metrics
    std::map<std::string, std::size_t> per_client;  // open connections by remote address
    std::map<std::string, std::size_t> per_token;   // by the token they authenticated as
    std::size_t streams = 0;
    std::map<std::string, std::size_t> streams_per_client;
    std::map<std::string, std::size_t> streams_per_token;
    std::map<std::uint64_t, Slot> slots;
    std::map<std::uint64_t, std::weak_ptr<ConnectionBase>> connections;
    std::size_t evicted = 0;
    std::size_t lingering = 0;  // refusals being drained
    std::uint64_t next_id = 1;
    std::chrono::steady_clock::time_point last_refusal_log{};
    std::size_t refused = 0;
    // Requests without a valid token: logged at most every 10 s, so a scanner cannot fill the
    // log, and an operator still sees that somebody is trying.
    std::size_t unauthorized = 0;
    std::chrono::steady_clock::time_point last_unauthorized_log{};
    void note_unauthorized(const std::string& peer, bool no_token) {
        ++unauthorized;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_unauthorized_log > std::chrono::seconds(10)) {
            spdlog::warn(
                "http: {} request(s) refused (401) since the last such line; the last "
                "from {} with {}",
                unauthorized, peer, no_token ? "no token" : "an unknown token");
            last_unauthorized_log = now;
            unauthorized = 0;
        }
    }
};

}  // namespace gyrocal::http
