#pragma once
// What the HTTP front needs of the daemon (docs/console.md "The web console"): the tokens, the
// control API's verbs as the socket has them, the event stream, and the metrics. The daemon
// implements it over its session registry; the tests over a fake. Every call is made on the
// io_context's thread, and every callback is called on it.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/tokens/token_store.hpp"

namespace gyrocal::http {

// A token's scope (docs/console.md "Tokens"): each allows what the one before it does, and more.
using tokens::Scope;
using tokens::to_string;

// Who a request's bearer token says is asking.
struct Principal {
    std::string name;  // the token's name, for the log
    Scope scope = Scope::view;
    std::string operator_name;  // who a control request acts as
};

class Backend {
  public:
    virtual ~Backend() = default;
    // The token's holder, or nullopt for an unknown, revoked or malformed token.
    virtual std::optional<Principal> authenticate(std::string_view token) = 0;
    // One control-API request line; its reply line goes to `done`, at once or later (start and
    // issue are prepared off the loop). `done` is called exactly once.
    virtual void request(std::string line, std::function<void(std::string reply)> done) = 0;
    // Every event (its kind, and its control-API EVENT line) of `session`, or of all, to
    // `sink` until unsubscribe(); `sink` returning false unsubscribes it. The subscription's id, or
    // 0 with the error reply line (an unknown session) in `error`.
    virtual std::size_t subscribe(
        const std::optional<std::string>& session,
        std::function<bool(std::string_view kind, std::string_view line)> sink,
        std::string& error) = 0;
    virtual void unsubscribe(std::size_t id) = 0;
    // The Prometheus text exposition (docs/console.md "Metrics").
    virtual std::string metrics() = 0;
};

}  // namespace gyrocal::http
