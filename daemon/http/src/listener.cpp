// The console's listening socket, its refusals and its stop (the connections are
// http_server.cpp).
#include "server_impl.hpp"

namespace gyrocal::http {

namespace {

// A refusal being written and drained: see Impl::refuse.
struct Refusal : std::enable_shared_from_this<Refusal> {
    Refusal(tcp::socket sock, std::string t, std::shared_ptr<HttpServer::Impl> s)
        : socket(std::move(sock)), text(std::move(t)), server(std::move(s)), timer(server->io) {}

    void start() {
        timer.expires_after(std::chrono::seconds(1));
        timer.async_wait([self = shared_from_this()](beast::error_code ec) {
            if (!ec) {
                self->finish();
            }
        });
        asio::async_write(socket, asio::buffer(text),
                          [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (ec) {
                                  self->finish();
                                  return;
                              }
                              beast::error_code ignored;
                              self->socket.shutdown(tcp::socket::shutdown_send, ignored);
                              self->drain();
                          });
    }
    void drain() {
        socket.async_read_some(asio::buffer(sink),
                               [self = shared_from_this()](beast::error_code ec, std::size_t) {
                                   if (ec) {
                                       self->finish();
                                       return;
                                   }
                                   self->drain();
                               });
    }
    void finish() {
        if (finished) {
            return;
        }
        finished = true;
        timer.cancel();
        beast::error_code ignored;
        socket.close(ignored);
        --server->lingering;
    }

    tcp::socket socket;
    std::string text;
    std::shared_ptr<HttpServer::Impl> server;
    asio::steady_timer timer;
    std::array<char, 512> sink{};
    bool finished = false;
};

}  // namespace

void HttpServer::Impl::refuse(tcp::socket s, std::string text) {
    // At most this many refusals are drained at once; past it, written and closed at once.
    constexpr std::size_t kMaxLingering = 64;
    if (lingering >= kMaxLingering) {
        beast::error_code ignored;
        s.non_blocking(true, ignored);
        s.write_some(asio::buffer(text), ignored);
        s.close(ignored);
        return;
    }
    ++lingering;
    std::make_shared<Refusal>(std::move(s), std::move(text), shared_from_this())->start();
}

HttpServer::HttpServer(asio::io_context& io, HttpConfig config, Backend& backend)
    : impl_(std::make_shared<Impl>(io, std::move(config), backend)) {}

HttpServer::~HttpServer() {
    stop();
}

Result<void> HttpServer::listen() {
    auto& s = *impl_;
    const std::string where = s.config.host + ":" + std::to_string(s.config.port);
    if (s.config.tls) {
        const auto& t = *s.config.tls;
        try {
            s.tls.emplace(asio::ssl::context::tls_server);
            s.tls->set_options(asio::ssl::context::default_workarounds |
                               asio::ssl::context::no_sslv2 | asio::ssl::context::no_sslv3 |
                               asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1 |
                               asio::ssl::context::single_dh_use);
        } catch (const boost::system::system_error& e) {
            return make_error(Errc::io, std::string{"http.tls: "} + e.what());
        }
        boost::system::error_code ec;
        s.tls->use_certificate_chain_file(t.cert.string(), ec);
        if (ec) {
            return make_error(Errc::io, "http.tls.cert: " + t.cert.string() + ": " + ec.message());
        }
        s.tls->use_private_key_file(t.key.string(), asio::ssl::context::pem, ec);
        if (ec) {
            return make_error(Errc::io, "http.tls.key: " + t.key.string() + ": " + ec.message());
        }
    }
    boost::system::error_code ec;
    for (const auto& n : s.config.allow) {
        if (n.find(':') != std::string::npos) {
            s.allow_v6.push_back(asio::ip::make_network_v6(n, ec));
        } else {
            s.allow_v4.push_back(asio::ip::make_network_v4(n, ec));
        }
        if (ec) {
            return make_error(Errc::invalid_argument, "http.allow: " + n + ": not a network");
        }
    }
    const auto address = asio::ip::make_address(s.config.host, ec);
    if (ec) {
        return make_error(Errc::invalid_argument,
                          "http.listen: " + s.config.host + " is not an IP address");
    }
    const tcp::endpoint endpoint{address, s.config.port};
    s.acceptor.open(endpoint.protocol(), ec);
    if (!ec) {
        s.acceptor.set_option(asio::socket_base::reuse_address(true), ec);
    }
    if (!ec) {
        s.acceptor.bind(endpoint, ec);
    }
    if (!ec) {
        s.acceptor.listen(asio::socket_base::max_listen_connections, ec);
    }
    if (ec) {
        return make_error(Errc::io, "http.listen " + where + ": " + ec.message());
    }
    s.port = s.acceptor.local_endpoint(ec).port();
    spdlog::info("http: listening on {}{}:{} ({}; at most {} connections, {} per client)",
                 s.tls ? "https://" : "http://",
                 address.is_v6() ? "[" + s.config.host + "]" : s.config.host, s.port,
                 s.tls ? "TLS" : "plain", s.config.max_connections,
                 s.config.max_connections_per_client);
    s.accept();
    return {};
}

std::uint16_t HttpServer::port() const {
    return impl_->port;
}

void HttpServer::stop() {
    auto& s = *impl_;
    if (s.backend == nullptr) {
        return;
    }
    boost::system::error_code ignored;
    s.acceptor.close(ignored);
    s.retry.cancel();
    // Collected first: closing one may end it, and it erases itself from the map.
    std::vector<std::shared_ptr<ConnectionBase>> open;
    for (const auto& [id, weak] : s.connections) {
        if (auto c = weak.lock()) {
            open.push_back(std::move(c));
        }
    }
    for (const auto& c : open) {
        c->close();
    }
    s.backend = nullptr;
}

}  // namespace gyrocal::http
