// The records page's HTTP server (page_server.hpp): Boost.Beast, synchronous, one connection
// at a time, on a loopback address.
#include "gyrocal/records/page_server.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <charconv>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "gyrocal/records/registers.hpp"
#include "gyrocal/records/render.hpp"
#include "gyrocal/tokens/token_store.hpp"

namespace gyrocal::records {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bh = boost::beast::http;
using tcp = asio::ip::tcp;

namespace {

constexpr std::size_t kMaxRequestBytes = 16 * 1024;
// As the console's (daemon/http): the page may reach its own origin only.
constexpr const char* kPolicy =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
    "img-src data:; connect-src 'self'; base-uri 'none'; form-action 'none'; "
    "frame-ancestors 'none'";

struct Reply {
    unsigned status = 200;
    std::string type = "application/json";
    std::string body;
    bool challenge = false;
};

Reply error_reply(unsigned status, const std::string& message) {
    return {status, "application/json", nlohmann::json{{"error", message}}.dump() + "\n", false};
}

int hex_digit(char c) {
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    if (c >= 'A' && c <= 'F') {
        return c - 'A' + 10;
    }
    return -1;
}

// %XX and + decoded; nothing for a malformed escape.
std::optional<std::string> decoded(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '+') {
            out += ' ';
        } else if (s[i] == '%') {
            if (i + 2 >= s.size()) {
                return std::nullopt;
            }
            const int hi = hex_digit(s[i + 1]);
            const int lo = hex_digit(s[i + 2]);
            if (hi < 0 || lo < 0) {
                return std::nullopt;
            }
            out += static_cast<char>(hi * 16 + lo);
            i += 2;
        } else {
            out += s[i];
        }
    }
    return out;
}

std::optional<std::map<std::string, std::string>> query_of(std::string_view q) {
    std::map<std::string, std::string> out;
    while (!q.empty()) {
        const auto amp = q.find('&');
        const std::string_view pair = q.substr(0, amp);
        q = amp == std::string_view::npos ? std::string_view{} : q.substr(amp + 1);
        if (pair.empty()) {
            continue;
        }
        const auto eq = pair.find('=');
        auto key = decoded(pair.substr(0, eq));
        auto value =
            decoded(eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1));
        if (!key || !value) {
            return std::nullopt;
        }
        out[*key] = *value;
    }
    return out;
}

}  // namespace

struct PageServer::Impl {
    explicit Impl(PageConfig c) : config(std::move(c)) {}

    Reply api(const std::string& path, const std::map<std::string, std::string>& q) {
        const auto get = [&q](const char* key) {
            const auto it = q.find(key);
            return it == q.end() ? std::string{} : it->second;
        };
        RecordsError error;
        if (path == "/api/records/certificates") {
            const CertificateFilter f{get("number"), get("serial"), get("customer"),
                                      get("since"),  get("until"),  get("station")};
            auto rows = registers->certificates(f, error);
            return rows ? Reply{200, "application/json", json_of(*rows), false}
                        : error_reply(503, error.message);
        }
        if (path == "/api/records/instrument") {
            if (get("serial").empty()) {
                return error_reply(400, "needs serial");
            }
            auto rows = registers->instrument(get("serial"), error);
            return rows ? Reply{200, "application/json", json_of(get("serial"), *rows), false}
                        : error_reply(503, error.message);
        }
        if (path == "/api/records/standards") {
            auto rows = registers->standards(get("due_before"), error);
            return rows ? Reply{200, "application/json", json_of(*rows), false}
                        : error_reply(503, error.message);
        }
        if (path == "/api/records/used-by") {
            if (get("serial").empty()) {
                return error_reply(400, "needs serial");
            }
            auto rows = registers->used_by(get("serial"), get("since"), error);
            return rows ? Reply{200, "application/json", json_of(get("serial"), *rows), false}
                        : error_reply(503, error.message);
        }
        if (path == "/api/records/refused") {
            auto rows = registers->refused(error);
            return rows ? Reply{200, "application/json", json_of(*rows), false}
                        : error_reply(503, error.message);
        }
        if (path == "/api/records/document") {
            int version = 0;
            const std::string v = get("version");
            if (!v.empty()) {
                const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), version);
                if (ec != std::errc{} || p != v.data() + v.size() || version < 0) {
                    return error_reply(400, "version: a whole number");
                }
            }
            const bool xml = get("xml") == "1";
            auto bytes = registers->document(get("station"), get("number"), version, xml, error);
            return bytes ? Reply{200, xml ? "application/xml" : "application/pdf", *bytes, false}
                         : error_reply(404, error.message);
        }
        return error_reply(404, "no such route");
    }

    Reply handle(const bh::request<bh::string_body>& req) {
        if (req.method() != bh::verb::get) {
            return error_reply(405, "read-only: GET only");
        }
        const std::string target{req.target()};
        const auto question = target.find('?');
        const std::string path = target.substr(0, question);
        if (path == "/" || path == "/records") {
            return {200, "text/html; charset=utf-8", std::string{records_html()}, false};
        }
        const auto q =
            query_of(question == std::string::npos ? std::string_view{}
                                                   : std::string_view{target}.substr(question + 1));
        if (!q) {
            return error_reply(400, "a malformed query");
        }
        // The console's scheme (docs/console.md "Tokens"): Authorization: Bearer TOKEN, read
        // against the tokens file again on each request, so a revocation holds at once.
        constexpr std::string_view kBearer = "Bearer ";
        const auto field = req[bh::field::authorization];
        const std::string_view a{field.data(), field.size()};
        if (a.size() <= kBearer.size() || a.substr(0, kBearer.size()) != kBearer) {
            Reply r = error_reply(401, "this route needs Authorization: Bearer TOKEN");
            r.challenge = true;
            return r;
        }
        std::optional<tokens::TokenRecord> who;
        try {
            who = tokens::TokenStore::load(config.tokens).authenticate(a.substr(kBearer.size()));
        } catch (const std::exception& e) {
            return error_reply(500, e.what());
        }
        if (!who) {
            Reply r = error_reply(401, "token refused");
            r.challenge = true;
            return r;
        }
        if (!tokens::permits(who->scope, tokens::Scope::records)) {
            return error_reply(403, "a token of scope records is needed, this one is " +
                                        std::string{tokens::to_string(who->scope)});
        }
        return api(path, *q);
    }

    void serve(tcp::socket& socket) {
        beast::flat_buffer buffer;
        bh::request_parser<bh::string_body> parser;
        parser.header_limit(kMaxRequestBytes);
        parser.body_limit(kMaxRequestBytes);
        beast::error_code ec;
        bh::read(socket, buffer, parser, ec);
        if (ec) {
            return;
        }
        const auto& req = parser.get();
        const Reply r = handle(req);
        bh::response<bh::string_body> res{static_cast<bh::status>(r.status), req.version()};
        res.set(bh::field::server, "gyrocal-archive");
        res.set(bh::field::content_type, r.type);
        res.set(bh::field::cache_control, "no-store");
        res.set("X-Content-Type-Options", "nosniff");
        res.set("Content-Security-Policy", kPolicy);
        if (r.challenge) {
            res.set(bh::field::www_authenticate, R"(Bearer realm="gyrocal-records")");
        }
        res.keep_alive(false);
        res.body() = r.body;
        res.prepare_payload();
        bh::write(socket, res, ec);
        socket.shutdown(tcp::socket::shutdown_send, ec);
    }

    PageConfig config;
    asio::io_context io;
    std::optional<tcp::acceptor> acceptor;
    std::unique_ptr<Registers> registers;
};

PageServer::PageServer(PageConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
PageServer::~PageServer() = default;

bool PageServer::listen(std::string& error) {
    beast::error_code ec;
    const auto address = asio::ip::make_address(impl_->config.address, ec);
    if (ec || !address.is_loopback()) {
        error = impl_->config.address + ": the records page listens on a loopback address only";
        return false;
    }
    try {
        (void)tokens::TokenStore::load(impl_->config.tokens);
    } catch (const std::exception& e) {
        error = e.what();
        return false;
    }
    RecordsError db;
    impl_->registers = Registers::open(impl_->config.conninfo, db);
    if (!impl_->registers) {
        error = db.message;
        return false;
    }
    auto& acceptor = impl_->acceptor.emplace(impl_->io);
    const tcp::endpoint endpoint{address, impl_->config.port};
    acceptor.open(endpoint.protocol(), ec);
    if (!ec) {
        acceptor.set_option(asio::socket_base::reuse_address(true), ec);
        acceptor.bind(endpoint, ec);
    }
    if (!ec) {
        acceptor.listen(asio::socket_base::max_listen_connections, ec);
    }
    if (ec) {
        error =
            impl_->config.address + ":" + std::to_string(impl_->config.port) + ": " + ec.message();
        return false;
    }
    return true;
}

std::uint16_t PageServer::port() const {
    return impl_->acceptor ? impl_->acceptor->local_endpoint().port() : 0;
}

void PageServer::run(const std::atomic<bool>& stop) {
    constexpr int kLookMs = 200;  // how often `stop` is looked at
    while (!stop) {
        pollfd listening{impl_->acceptor->native_handle(), POLLIN, 0};
        if (::poll(&listening, 1, kLookMs) <= 0) {
            continue;  // nothing yet, or a signal
        }
        tcp::socket socket{impl_->io};
        beast::error_code ec;
        impl_->acceptor->accept(socket, ec);
        if (!ec) {
            // A slow or silent client may not hold the page: each connection has 5 s.
            const timeval limit{5, 0};
            ::setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
            ::setsockopt(socket.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &limit, sizeof limit);
            impl_->serve(socket);
        }
    }
}

int serve_records(const std::string& listen, const std::filesystem::path& tokens,
                  const std::string& conninfo, const std::atomic<bool>& stop, std::ostream& out,
                  std::ostream& err) {
    const auto colon = listen.rfind(':');
    unsigned port = 0;
    const char* end = listen.data() + listen.size();
    if (colon == std::string::npos ||
        std::from_chars(listen.data() + colon + 1, end, port).ptr != end || port > 65535) {
        err << "gyrocal-archive serve: --listen: expected ADDRESS:PORT, got '" << listen << "'\n";
        return 2;
    }
    PageConfig config;
    config.address = listen.substr(0, colon);
    config.port = static_cast<std::uint16_t>(port);
    config.tokens = tokens;
    config.conninfo = conninfo;
    PageServer server{config};
    std::string error;
    if (!server.listen(error)) {
        err << "gyrocal-archive serve: " << error << "\n";
        return 1;
    }
    out << "records page on http://" << config.address << ":" << server.port() << "/" << std::endl;
    server.run(stop);
    return 0;
}

int records_token(const std::string& verb, const std::string& name,
                  const std::filesystem::path& tokens, std::ostream& out, std::ostream& err) {
    try {
        auto store = tokens::TokenStore::load(tokens);
        if (verb == "revoke") {
            if (auto done = store.revoke(name); !done) {
                err << "gyrocal-archive token revoke: " << done.error().message << "\n";
                return 1;
            }
            return 0;
        }
        auto made = store.create(name, tokens::Scope::records, "");
        if (!made) {
            err << "gyrocal-archive token create: " << made.error().message << "\n";
            return 1;
        }
        out << made.value().second << "\n";
        return 0;
    } catch (const std::exception& e) {
        err << "gyrocal-archive token: " << e.what() << "\n";
        return 1;
    }
}

}  // namespace gyrocal::records
