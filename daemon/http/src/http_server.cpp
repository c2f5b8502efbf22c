#include "gyrocal/http/http_server.hpp"

#include <algorithm>
#include <cctype>
#include <deque>
#include <nlohmann/json.hpp>

#include "gyrocal/api/base64.hpp"
#include "gyrocal/http/routes.hpp"
#include "server_impl.hpp"

namespace gyrocal::http {

using Json = nlohmann::json;

std::string error_body(std::string_view code, std::string_view message) {
    return Json{{"ok", false}, {"error", {{"code", code}, {"message", message}}}}.dump(
        -1, ' ', false, Json::error_handler_t::replace);
}

namespace {

// A TLS handshake and a graceful TLS close each get this long.
constexpr auto kHandshakeTime = std::chrono::seconds(10);
// A response (or an event) not taken by the client this long closes the connection.
constexpr auto kWriteTime = std::chrono::seconds(30);

// The page carries its script and style inline and fetches only its own origin's API.
constexpr const char* kDashboardPolicy =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
    "img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'";

struct Response {
    unsigned status = 200;
    std::string content_type = "application/json";
    std::string body;
    bool close = false;      // close the connection once sent
    bool challenge = false;  // 401: say how to authenticate
};

Response json_error(unsigned status, std::string_view code, std::string_view message,
                    bool close = false) {
    Response r{status, "application/json", error_body(code, message), close, status == 401};
    return r;
}

}  // namespace
namespace {

// Beast's string_view, for spdlog and std::string.
std::string_view view(beast::string_view s) {
    return {s.data(), s.size()};
}

template <class Stream>
auto& lowest(Stream& s) {
    return beast::get_lowest_layer(s);
}

template <class Stream>
class Connection : public ConnectionBase, public std::enable_shared_from_this<Connection<Stream>> {
  public:
    Connection(std::shared_ptr<HttpServer::Impl> server, Stream stream, std::uint64_t id,
               std::string peer)
        : server_(std::move(server)),
          stream_(std::move(stream)),
          id_(id),
          peer_(std::move(peer)),
          // The buffer holds one request's header; its body goes to the parser's own string.
          buffer_(server_->config.max_request_bytes + 1024),
          keepalive_(server_->io),
          waiting_since_(std::chrono::steady_clock::now()) {}

    ~Connection() override {
        unsubscribe();
        server_->release(id_);
    }

    [[nodiscard]] std::optional<std::chrono::steady_clock::time_point> waiting_since()
        const override {
        return waiting_since_;
    }

    void start() {
        if constexpr (std::is_same_v<Stream, beast::ssl_stream<beast::tcp_stream>>) {
            lowest(stream_).expires_after(
                std::min<std::chrono::steady_clock::duration>(kHandshakeTime, header_time()));
            stream_.async_handshake(asio::ssl::stream_base::server,
                                    [self = this->shared_from_this()](beast::error_code ec) {
                                        if (ec) {
                                            spdlog::debug("http {}: TLS handshake: {}", self->peer_,
                                                          ec.message());
                                            self->close();
                                            return;
                                        }
                                        self->read_header();
                                    });
        } else {
            read_header();
        }
    }

    void close() override {
        if (closed_) {
            return;
        }
        closed_ = true;
        unsubscribe();
        keepalive_.cancel();
        beast::error_code ignored;
        lowest(stream_).socket().shutdown(tcp::socket::shutdown_both, ignored);
        lowest(stream_).socket().close(ignored);
    }

  private:
    void unsubscribe() {
        if (subscription_ != 0 && server_->backend != nullptr) {
            server_->backend->unsubscribe(subscription_);
        }
        subscription_ = 0;
    }

    std::chrono::milliseconds header_time() const {
        return std::chrono::milliseconds(static_cast<long>(server_->config.header_s * 1000));
    }

    // After a response: a keep-alive connection may be silent for idle_s before its next
    // request's first byte; from that byte its header has header_s, as the first one has from
    // the accept. A client trickling a header byte by byte costs header_s, not idle_s.
    void next_request() {
        if (closed_) {
            return;
        }
        waiting_since_ = std::chrono::steady_clock::now();
        if (buffer_.size() > 0) {
            read_header();
            return;
        }
        lowest(stream_).expires_after(
            std::chrono::milliseconds(static_cast<long>(server_->config.idle_s * 1000)));
        stream_.async_read_some(buffer_.prepare(1024), [self = this->shared_from_this()](
                                                           beast::error_code ec, std::size_t n) {
            if (ec || self->closed_) {
                self->close();
                return;
            }
            self->buffer_.commit(n);
            self->read_header();
        });
    }

    void read_header() {
        if (closed_) {
            return;
        }
        parser_.emplace();
        parser_->header_limit(static_cast<std::uint32_t>(server_->config.max_request_bytes));
        parser_->body_limit(server_->config.max_request_bytes);
        lowest(stream_).expires_after(header_time());
        bh::async_read_header(stream_, buffer_, *parser_,
                              [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                                  self->on_header(ec);
                              });
    }

    void on_header(beast::error_code ec) {
        if (closed_) {
            return;
        }
        waiting_since_.reset();
        if (ec == bh::error::end_of_stream || ec == beast::error::timeout ||
            ec == asio::error::eof || ec == asio::error::connection_reset ||
            ec == asio::error::operation_aborted) {
            close();
            return;
        }
        if (ec == bh::error::header_limit || ec == bh::error::buffer_overflow) {
            respond(json_error(431, "oversized",
                               "the request's header is over " +
                                   std::to_string(server_->config.max_request_bytes) + " bytes",
                               true));
            return;
        }
        if (ec == bh::error::body_limit) {
            respond(too_large());
            return;
        }
        if (ec) {
            respond(
                json_error(400, "bad_request", "not an HTTP/1.1 request: " + ec.message(), true));
            return;
        }
        auto& req = parser_->get();
        keep_alive_ = req.keep_alive();
        const auto fields = static_cast<std::size_t>(std::distance(req.begin(), req.end()));
        if (fields > server_->config.max_header_fields) {
            respond(json_error(431, "oversized",
                               "the request has " + std::to_string(fields) +
                                   " header fields; at most " +
                                   std::to_string(server_->config.max_header_fields),
                               true));
            return;
        }
        // Only chunked is a transfer coding this server reads; any other (or chunked beside a
        // Content-Length) would frame the body differently here than in a proxy in front, and
        // what one takes for the body the other takes for a second request (RFC 9112 6.1).
        if (req.find(bh::field::transfer_encoding) != req.end()) {
            std::string coding{view(req[bh::field::transfer_encoding])};
            std::transform(coding.begin(), coding.end(), coding.begin(),
                           [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
            const auto first = coding.find_first_not_of(" \t");
            const auto last = coding.find_last_not_of(" \t");
            coding = first == std::string::npos ? "" : coding.substr(first, last - first + 1);
            if (coding != "chunked" || req.count(bh::field::transfer_encoding) != 1 ||
                req.find(bh::field::content_length) != req.end()) {
                respond(json_error(400, "bad_request",
                                   "Transfer-Encoding: only chunked, alone and without "
                                   "Content-Length, is accepted",
                                   true));
                return;
            }
        }
        // What follows the header unread (a body we refuse) would be taken for the next
        // request: a refusal before the body closes the connection.
        const bool body_pending = !parser_->is_done();
        auto routed = route(view(req.method_string()), view(req.target()));
        if (const auto* e = std::get_if<RouteError>(&routed)) {
            respond(json_error(e->status, e->status == 405 ? "method_not_allowed" : "not_found",
                               e->message, body_pending));
            return;
        }
        route_ = std::get<Route>(std::move(routed));
        if (server_->reserved(id_) && route_.shape != Shape::healthz &&
            route_.shape != Shape::metrics) {
            respond(json_error(503, "busy",
                               "the console is full; only /healthz and /metrics are served "
                               "now, try again later",
                               true));
            return;
        }
        if (route_.need) {
            const std::string_view a = view(req[bh::field::authorization]);
            constexpr std::string_view kBearer = "Bearer ";
            std::optional<Principal> who;
            if (a.size() > kBearer.size() && a.substr(0, kBearer.size()) == kBearer &&
                server_->backend != nullptr) {
                who = server_->backend->authenticate(a.substr(kBearer.size()));
            }
            if (!who) {
                server_->note_unauthorized(peer_, a.empty());
                respond(json_error(401, "unauthorized",
                                   a.empty() ? "this route needs Authorization: Bearer TOKEN"
                                             : "the token is not known (revoked, or mistyped)",
                                   body_pending));
                return;
            }
            if (!tokens::permits(who->scope, *route_.need)) {
                spdlog::info("http {}: token {} ({}) refused {} {}", peer_, who->name,
                             to_string(who->scope), view(req.method_string()), view(req.target()));
                respond(json_error(403, "forbidden",
                                   "token " + who->name + " has scope " +
                                       std::string{to_string(who->scope)} + "; " +
                                       std::string{view(req.method_string())} + " " +
                                       std::string{view(req.target())} + " needs " +
                                       std::string{to_string(*route_.need)},
                                   body_pending));
                return;
            }
            if (!server_->take_token(id_, who->name)) {
                respond(json_error(503, "busy",
                                   "token " + who->name + " has " +
                                       std::to_string(server_->config.max_connections_per_token) +
                                       " connections open, its limit; try again later",
                                   true));
                return;
            }
            principal_ = std::move(*who);
        }
        if (body_pending) {
            if (req[bh::field::expect] == "100-continue") {
                // curl waits for this before it sends a body over 1 KiB.
                auto cont =
                    std::make_shared<bh::response<bh::empty_body>>(bh::status::continue_, 11);
                bh::async_write(
                    stream_, *cont,
                    [self = this->shared_from_this(), cont](beast::error_code e, std::size_t) {
                        if (e) {
                            self->close();
                            return;
                        }
                        self->read_body();
                    });
                return;
            }
            read_body();
            return;
        }
        handle();
    }

    void read_body() {
        bh::async_read(stream_, buffer_, *parser_,
                       [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                           if (self->closed_) {
                               return;
                           }
                           if (ec == bh::error::body_limit) {
                               self->respond(self->too_large());
                               return;
                           }
                           if (ec) {
                               self->close();
                               return;
                           }
                           self->handle();
                       });
    }

    Response too_large() const {
        return json_error(413, "oversized",
                          "the request's body is over " +
                              std::to_string(server_->config.max_request_bytes) + " bytes",
                          true);
    }

    void handle() {
        auto& req = parser_->get();
        switch (route_.shape) {
            case Shape::healthz:
                respond({200, "application/json", R"({"ok":true})"});
                return;
            case Shape::dashboard:
                respond({200, "text/html; charset=utf-8", std::string{dashboard_html()}});
                return;
            case Shape::metrics:
                respond({200, "text/plain; version=0.0.4; charset=utf-8",
                         server_->backend != nullptr ? server_->backend->metrics() : ""});
                return;
            case Shape::events:
                start_events();
                return;
            case Shape::whoami:
                // What the page may offer this token (issue 25): never the token itself.
                respond({200, "application/json",
                         dump(Json{{"ok", true},
                                   {"name", principal_.name},
                                   {"scope", std::string{to_string(principal_.scope)}},
                                   {"operator", principal_.operator_name}})});
                return;
            default:
                break;
        }
        if (route_.post) {
            const std::string_view type = view(req[bh::field::content_type]);
            if (!req.body().empty() && type.substr(0, 16) != "application/json") {
                respond(json_error(415, "bad_request",
                                   "the body must be Content-Type: application/json"));
                return;
            }
        }
        std::string why;
        auto line = request_line(route_, req.body(), principal_, why);
        if (!line) {
            respond(json_error(400, "bad_request", why));
            return;
        }
        if (route_.post) {
            spdlog::info("http {}: token {} (operator {}): {} {}", peer_, principal_.name,
                         principal_.operator_name, view(req.method_string()), view(req.target()));
        }
        server_->backend->request(
            std::move(*line),
            [self = this->shared_from_this()](std::string reply) { self->on_reply(reply); });
    }

    void on_reply(const std::string& line) {
        if (closed_) {
            return;
        }
        Json reply = Json::parse(line, nullptr, false);
        if (reply.is_discarded() || !reply.is_object()) {
            respond(json_error(500, "internal", "the daemon's reply is not JSON"));
            return;
        }
        reply.erase("id");
        if (!reply.value("ok", false)) {
            const std::string code = reply.contains("error") && reply["error"].is_object()
                                         ? reply["error"].value("code", "internal")
                                         : "internal";
            respond({status_for(code), "application/json", dump(reply)});
            return;
        }
        try {
            switch (route_.shape) {
                case Shape::stations:
                case Shape::sessions: {
                    const char* key = route_.shape == Shape::stations ? "stations" : "sessions";
                    Json out{{"ok", true}, {key, reply.at(key)}};
                    if (route_.shape == Shape::sessions) {
                        for (const char* page : {"total", "offset", "limit"}) {
                            if (reply.contains(page)) {
                                out[page] = reply[page];  // the past sessions' page (issue 25)
                            }
                        }
                    }
                    respond({200, "application/json", dump(out)});
                    return;
                }
                case Shape::raw_csv:
                    respond(
                        {200, "text/csv; charset=utf-8", reply.at("raw_csv").get<std::string>()});
                    return;
                case Shape::pdf: {
                    auto pdf = decode_base64(reply.at("pdf_base64").get<std::string>());
                    if (!pdf) {
                        respond(json_error(500, "internal", pdf.error().describe()));
                        return;
                    }
                    respond({200, "application/pdf", std::move(pdf.value())});
                    return;
                }
                case Shape::xml:
                    respond({200, "application/xml; charset=utf-8",
                             reply.at("xml").get<std::string>()});
                    return;
                default:
                    respond({route_.success, "application/json", dump(reply)});
                    return;
            }
        } catch (const Json::exception& e) {
            respond(json_error(500, "internal",
                               std::string{"the daemon's reply lacks a field: "} + e.what()));
        }
    }

    static std::string dump(const Json& j) {
        return j.dump(-1, ' ', false, Json::error_handler_t::replace);
    }

    void respond(Response r) {
        if (closed_) {
            return;
        }
        auto res =
            std::make_shared<bh::response<bh::string_body>>(static_cast<bh::status>(r.status), 11);
        res->set(bh::field::server, "gyrocald");
        res->set(bh::field::content_type, r.content_type);
        res->set(bh::field::cache_control, "no-store");
        res->set("X-Content-Type-Options", "nosniff");
        res->set("Referrer-Policy", "no-referrer");
        if (route_.shape == Shape::dashboard) {
            res->set("Content-Security-Policy", kDashboardPolicy);
        }
        if (r.challenge) {
            res->set(bh::field::www_authenticate, R"(Bearer realm="gyrocald")");
        }
        const bool close_after = r.close || !keep_alive_ || server_->reserved(id_);
        res->keep_alive(!close_after);
        res->body() = std::move(r.body);
        res->prepare_payload();
        lowest(stream_).expires_after(kWriteTime);
        bh::async_write(
            stream_, *res,
            [self = this->shared_from_this(), res, close_after](beast::error_code ec, std::size_t) {
                if (ec || close_after) {
                    self->close();
                    return;
                }
                self->route_ = {};
                self->principal_ = {};
                self->next_request();
            });
    }

    // ---- Server-Sent Events ----

    void start_events() {
        if (const auto refusal = server_->take_stream(id_)) {
            respond(json_error(refusal->first, refusal->first == 503 ? "busy" : "too_many",
                               refusal->second, true));
            return;
        }
        std::string error;
        std::weak_ptr<Connection> weak = this->shared_from_this();
        subscription_ = server_->backend->subscribe(
            route_.session,
            [weak](std::string_view kind, std::string_view line) {
                const auto self = weak.lock();
                return self && self->push_event(kind, line);
            },
            error);
        if (subscription_ == 0) {
            on_reply(error);
            return;
        }
        // The stream is the rest of the connection: no length, closed by either side.
        lowest(stream_).expires_never();
        std::string head =
            "HTTP/1.1 200 OK\r\nServer: gyrocald\r\nContent-Type: text/event-stream; "
            "charset=utf-8\r\nCache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n"
            "Connection: close\r\n\r\n: subscribed\n\n";
        queue(std::move(head));
        watch_close();
        keepalive();
    }

    bool push_event(std::string_view kind, std::string_view line) {
        if (closed_) {
            return false;
        }
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) {
            line.remove_suffix(1);
        }
        std::string text;
        text.reserve(line.size() + kind.size() + 16);
        text.append("event: ").append(kind).append("\ndata: ").append(line).append("\n\n");
        if (queued_ + text.size() > server_->config.subscriber_queue_bytes) {
            spdlog::warn("http {}: an event stream fell {} bytes behind; closed", peer_, queued_);
            close();
            return false;
        }
        queue(std::move(text));
        return true;
    }

    void queue(std::string text) {
        queued_ += text.size();
        out_.push_back(std::move(text));
        write_next();
    }

    void write_next() {
        if (writing_ || out_.empty() || closed_) {
            return;
        }
        writing_ = true;
        asio::async_write(stream_, asio::buffer(out_.front()),
                          [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                              self->writing_ = false;
                              if (ec || self->closed_) {
                                  self->close();
                                  return;
                              }
                              self->queued_ -= self->out_.front().size();
                              self->out_.pop_front();
                              self->write_next();
                          });
    }

    // A stream's client sends nothing more: anything it sends, or its close, ends the stream.
    void watch_close() {
        stream_.async_read_some(
            asio::buffer(sink_),
            [self = this->shared_from_this()](beast::error_code, std::size_t) { self->close(); });
    }

    void keepalive() {
        keepalive_.expires_after(
            std::chrono::milliseconds(static_cast<long>(server_->config.keepalive_s * 1000)));
        keepalive_.async_wait(
            [weak = std::weak_ptr<Connection>(this->shared_from_this())](beast::error_code ec) {
                const auto self = weak.lock();
                if (ec || !self || self->closed_) {
                    return;
                }
                if (self->out_.empty()) {
                    self->queue(": keep-alive\n\n");
                }
                self->keepalive();
            });
    }

    std::shared_ptr<HttpServer::Impl> server_;
    Stream stream_;
    std::uint64_t id_;
    std::string peer_;
    beast::flat_buffer buffer_;
    std::optional<bh::request_parser<bh::string_body>> parser_;
    Route route_;
    Principal principal_;
    bool keep_alive_ = true;
    bool closed_ = false;
    // The event stream.
    std::size_t subscription_ = 0;
    std::deque<std::string> out_;
    std::size_t queued_ = 0;
    bool writing_ = false;
    std::array<char, 256> sink_{};
    asio::steady_timer keepalive_;
    std::optional<std::chrono::steady_clock::time_point> waiting_since_;
};

}  // namespace

void HttpServer::Impl::accept() {
    acceptor.async_accept([self = shared_from_this()](beast::error_code ec, tcp::socket s) {
        if (self->backend == nullptr || ec == asio::error::operation_aborted) {
            return;
        }
        if (ec) {
            // Out of descriptors (EMFILE) and the like: the listener is fine; wait and go on.
            spdlog::warn("http: accept: {}; retrying in 100 ms", ec.message());
            self->retry.expires_after(std::chrono::milliseconds(100));
            self->retry.async_wait([self](beast::error_code e) {
                if (!e && self->backend != nullptr) {
                    self->accept();
                }
            });
            return;
        }
        beast::error_code peer_ec;
        const auto remote = s.remote_endpoint(peer_ec);
        const std::string peer = peer_ec ? "(unknown)" : remote.address().to_string();
        const auto& c = self->config;
        if (peer_ec || !self->allowed(remote.address())) {
            // Not a client of this console (http.allow): closed before a byte is read.
            ++self->refused;
            const auto now = std::chrono::steady_clock::now();
            if (now - self->last_refusal_log > std::chrono::seconds(10)) {
                spdlog::warn(
                    "http: {} refused: not in http.allow ({} refused since the last "
                    "such line)",
                    peer, self->refused);
                self->last_refusal_log = now;
                self->refused = 0;
            }
            beast::error_code ignored;
            s.close(ignored);
            self->accept();
            return;
        }
        // One address past its share is refused; past the total, the client waiting longest
        // for its header makes room, else a reserved slot serves /healthz and /metrics, else
        // the 503 (issue 30 item 6: no client, token or stream can take the console).
        bool reserved = false;
        bool refuse = self->per_client[peer] >= c.max_connections_per_client;
        if (!refuse && self->open >= c.max_connections && !self->evict_one_waiting()) {
            reserved = self->reserved_open < c.reserved_connections;
            refuse = !reserved;
        }
        if (refuse) {
            if (self->per_client[peer] == 0) {
                self->per_client.erase(peer);
            }
            ++self->refused;
            const auto now = std::chrono::steady_clock::now();
            if (now - self->last_refusal_log > std::chrono::seconds(10)) {
                spdlog::warn(
                    "http: {} refused: {} connections open (at most {}, {} per client; "
                    "{} refused since the last such line)",
                    peer, self->open, c.max_connections, c.max_connections_per_client,
                    self->refused);
                self->last_refusal_log = now;
                self->refused = 0;
            }
            const std::string busy = error_body("busy", "too many connections; try again later");
            self->refuse(std::move(s),
                         "HTTP/1.1 503 Service Unavailable\r\nContent-Type: "
                         "application/json\r\nConnection: close\r\nContent-Length: " +
                             std::to_string(busy.size()) + "\r\n\r\n" + busy);
        } else {
            if (reserved) {
                ++self->reserved_open;
            } else {
                ++self->open;
            }
            ++self->per_client[peer];
            const std::uint64_t id = self->next_id++;
            self->slots.emplace(id, Slot{peer, {}, false, reserved});
            std::shared_ptr<ConnectionBase> conn;
            if (self->tls) {
                auto tc = std::make_shared<Connection<beast::ssl_stream<beast::tcp_stream>>>(
                    self,
                    beast::ssl_stream<beast::tcp_stream>(beast::tcp_stream(std::move(s)),
                                                         *self->tls),
                    id, peer);
                tc->start();
                conn = tc;
            } else {
                auto pc = std::make_shared<Connection<beast::tcp_stream>>(
                    self, beast::tcp_stream(std::move(s)), id, peer);
                pc->start();
                conn = pc;
            }
            self->connections.emplace(id, conn);
        }
        self->accept();
    });
}

}  // namespace gyrocal::http
