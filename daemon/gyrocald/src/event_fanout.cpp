// The event fan-out (docs/control-api.md "Control API", events): a session's events, from its thread, to
// the alerts, the socket's subscribers and the HTTP event streams, on the loop. A subscriber
// further behind than subscriber_queue_bytes is dropped, never waited for.

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>

#include "client.hpp"
#include "gyrocal/alerts/alerts.hpp"
#include "gyrocal/control/reply.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

std::size_t Server::subscribe(const std::optional<std::string>& session, EventSink sink,
                              std::string& error) {
    if (session && !journal_.session(*session)) {
        error =
            control::encode_error(Json{}, ErrorCode::not_found, "no session '" + *session + "'");
        return 0;
    }
    const std::size_t id = next_listener_++;
    listeners_.emplace(id, Listener{session, std::move(sink)});
    return id;
}

void Server::unsubscribe(std::size_t id) {
    listeners_.erase(id);
}

std::string Server::subscribe_client(Client& c, const Json& id,
                                     const control::SubscribeRequest& r) {
    if (r.session && !journal_.session(*r.session)) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + *r.session + "'");
    }
    c.subscribed = true;
    c.filter = r.session;
    return control::encode_ok(id, {{"subscribed", r.session ? Json(*r.session) : Json(nullptr)}});
}

void Server::on_event(const std::string& session, const std::string& kind,
                      const session::Json& fields) {
    // On the session's thread.
    if (kind != "progress" && kind != "reading") {
        spdlog::info(
            "session {}: {}{}{}", session, kind,
            fields.contains("reason") && !fields["reason"].get<std::string>().empty() ? ": " : "",
            fields.contains("reason") ? fields["reason"].get<std::string>() : "");
    }
    post_event(session, kind, fields);
}

void Server::post_event(const std::string& session, const std::string& kind,
                        const session::Json& fields) {
    // Formatted by the caller's thread, handed over to the loop.
    std::string line = control::encode_event(session, kind, fields);
    asio::post(io_, [this, session, kind, fields, line = std::move(line)] {
        if (alerts_) {
            alerts_->on_event(session, kind, fields);  // on the loop, as docs/console.md "Alerts" says
        }
        broadcast(session, kind, line);
    });
}

void Server::broadcast(const std::string& session, const std::string& kind,
                       const std::string& line) {
    // The HTTP event streams: ids first, since a sink may end its own subscription.
    std::vector<std::size_t> ids;
    for (const auto& [lid, l] : listeners_) {
        if (!l.filter || *l.filter == session) {
            ids.push_back(lid);
        }
    }
    for (const auto lid : ids) {
        const auto it = listeners_.find(lid);
        if (it != listeners_.end() && !it->second.sink(kind, line)) {
            listeners_.erase(lid);
        }
    }
    std::vector<std::shared_ptr<Client>> slow;
    for (const auto& c : clients_) {
        if (!c->subscribed || (c->filter && *c->filter != session)) {
            continue;
        }
        if (c->queued_events + line.size() > config_.subscriber_queue_bytes) {
            slow.push_back(c);
            continue;
        }
        send(c, line, true);
    }
    for (const auto& c : slow) {
        drop(c, "a subscriber fell " + std::to_string(c->queued_events) +
                    " bytes behind its event stream");
    }
}

}  // namespace gyrocal::daemon
