// The console's HTTP server over a fake backend, on 127.0.0.1: tokens and scopes, the limits,
// the event stream and TLS (docs/console.md "The web console"). The daemon's own routes are tested
// end to end in tests/integration/daemon/http_test.py.
#include "gyrocal/http/http_server.hpp"

#include <gtest/gtest.h>

#include <boost/asio/buffers_iterator.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "http_fixture.hpp"
#include "temp_file.hpp"

namespace gyrocal::http {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bh = beast::http;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;
using namespace gyrocal::http::testing;

TEST(HttpServer, HealthzAndThePageNeedNoTokenEverythingElseDoes) {
    Console c;
    auto res = call(c.port, "GET", "/healthz");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(res.body(), R"({"ok":true})");
    res = call(c.port, "GET", "/");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_NE(std::string{res[bh::field::content_type]}.find("text/html"), std::string::npos);
    EXPECT_NE(std::string{res["Content-Security-Policy"]}.find("connect-src 'self'"),
              std::string::npos);
    for (const char* target :
         {"/api/v1/status", "/api/v1/sessions/S1", "/metrics", "/api/v1/events"}) {
        res = call(c.port, "GET", target);
        EXPECT_EQ(res.result_int(), 401) << target;
        EXPECT_EQ(code_of(res), "unauthorized");
        EXPECT_EQ(std::string{res[bh::field::www_authenticate]}, R"(Bearer realm="gyrocald")");
        res = call(c.port, "GET", target, "wrong");
        EXPECT_EQ(res.result_int(), 401) << target;
    }
    // A path that is no route is 404 whoever asks: there is nothing there to guard.
    EXPECT_EQ(call(c.port, "GET", "/api/v1/no-such-route").result_int(), 404);
    EXPECT_TRUE(c.backend.lines.empty());  // nothing reached the daemon
}

TEST(HttpServer, AViewTokenReadsButEveryPostIsForbidden) {
    Console c;
    auto res = call(c.port, "GET", "/api/v1/status", "V");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(Json::parse(res.body()), (Json{{"ok", true}, {"verb", "status"}}));  // id removed
    for (const char* target : {"/api/v1/sessions", "/api/v1/sessions/S1/pause",
                               "/api/v1/sessions/S1/resume", "/api/v1/sessions/S1/abort",
                               "/api/v1/sessions/S1/confirm", "/api/v1/sessions/S1/issue"}) {
        res = call(c.port, "POST", target, "V", "{}");
        EXPECT_EQ(res.result_int(), 403) << target;
        EXPECT_EQ(code_of(res), "forbidden");
    }
    // A control token may not issue either: that is a signatory's issue token's (issue 25).
    EXPECT_EQ(call(c.port, "POST", "/api/v1/sessions/S1/issue", "C", "{}").result_int(), 403);
    EXPECT_EQ(c.backend.lines.size(), 1U);  // the status only
}

TEST(HttpServer, OnlyTheSignatorysTokenIssuesAndThePageLearnsWhatItMayOffer) {
    Console c;
    // Issue 25: the issue token issues as its signatory, and may neither control nor start.
    auto res = call(c.port, "POST", "/api/v1/sessions/S1/issue", "I", "{}");
    EXPECT_EQ(res.result_int(), 200);
    ASSERT_EQ(c.backend.lines.size(), 1U);
    EXPECT_EQ(Json::parse(c.backend.lines[0]), (Json{{"id", 1},
                                                     {"verb", "issue"},
                                                     {"session", "S1"},
                                                     {"operator", "Zhao Min"},
                                                     {"signatory", "Zhao Min"}}));
    EXPECT_EQ(call(c.port, "POST", "/api/v1/sessions/S1/pause", "I", "{}").result_int(), 403);
    res = call(c.port, "GET", "/api/v1/whoami", "I");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(Json::parse(res.body()),
              (Json{{"ok", true}, {"name", "zhao"}, {"scope", "issue"}, {"operator", "Zhao Min"}}));
    EXPECT_EQ(Json::parse(call(c.port, "GET", "/api/v1/whoami", "V").body())["scope"], "view");
    EXPECT_EQ(c.backend.lines.size(), 1U);  // whoami asks the daemon nothing
}

TEST(HttpServer, AControlRequestActsAsTheTokensOperator) {
    Console c;
    const auto res = call(c.port, "POST", "/api/v1/sessions/S1/confirm", "C", R"({"prompt_id":3})");
    EXPECT_EQ(res.result_int(), 200);
    ASSERT_EQ(c.backend.lines.size(), 1U);
    EXPECT_EQ(Json::parse(c.backend.lines[0]), (Json{{"id", 1},
                                                     {"verb", "confirm"},
                                                     {"session", "S1"},
                                                     {"prompt_id", 3},
                                                     {"operator", "Li Wei"}}));
    EXPECT_EQ(call(c.port, "POST", "/api/v1/sessions", "C", "{}").result_int(), 201);
    EXPECT_EQ(
        call(c.port, "POST", "/api/v1/sessions/S1/pause", "C", R"({"operator":"x"})").result_int(),
        400);
}

TEST(HttpServer, RepliesAreShapedAndErrorsHaveTheirStatus) {
    Console c;
    auto res = call(c.port, "GET", "/api/v1/sessions/missing", "V");
    EXPECT_EQ(res.result_int(), 404);
    EXPECT_EQ(code_of(res), "not_found");
    res = call(c.port, "GET", "/api/v1/sessions/S1/raw.csv", "V");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(res.body(), "item,t_s\nBs,1\n");
    res = call(c.port, "GET", "/api/v1/sessions/S1/certificate.pdf", "V");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(std::string{res[bh::field::content_type]}, "application/pdf");
    EXPECT_EQ(res.body(), "%PDF-");
    res = call(c.port, "GET", "/metrics", "V");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(std::string{res[bh::field::content_type]},
              "text/plain; version=0.0.4; charset=utf-8");
    EXPECT_EQ(call(c.port, "GET", "/nowhere", "V").result_int(), 404);
    EXPECT_EQ(call(c.port, "PUT", "/api/v1/status", "V").result_int(), 405);
}

TEST(HttpServer, OversizedRequestsAre413And431AndTheServerGoesOn) {
    HttpConfig cfg;
    cfg.max_request_bytes = 4096;
    cfg.max_header_fields = 16;
    Console c(cfg);
    // A body one byte over the limit: refused from its Content-Length, before it is read.
    const std::string big(4097, ' ');
    auto res = call(c.port, "POST", "/api/v1/sessions/S1/pause", "C", big);
    EXPECT_EQ(res.result_int(), 413);
    EXPECT_EQ(code_of(res), "oversized");
    // 17 header fields: Host, Connection, Authorization and 14 more.
    std::string raw =
        "GET /api/v1/status HTTP/1.1\r\nHost: x\r\nConnection: close\r\n"
        "Authorization: Bearer V\r\n";
    for (int i = 0; i < 14; ++i) {
        raw += "X-" + std::to_string(i) + ": y\r\n";
    }
    res = send_raw(c.port, raw + "\r\n");
    EXPECT_EQ(res.result_int(), 431);
    // A header over the byte limit.
    res = send_raw(c.port, "GET / HTTP/1.1\r\nX: " + std::string(5000, 'a') + "\r\n\r\n");
    EXPECT_EQ(res.result_int(), 431);
    // Not HTTP at all.
    res = send_raw(c.port, "\x16\x03\x01 hello\r\n\r\n");
    EXPECT_EQ(res.result_int(), 400);
    EXPECT_EQ(call(c.port, "GET", "/healthz").result_int(), 200);
    EXPECT_TRUE(c.backend.lines.empty());
}

TEST(HttpServer, ConnectionsPerClientAreBounded) {
    HttpConfig cfg;
    cfg.max_connections_per_client = 2;
    Console c(cfg);
    asio::io_context io;
    tcp::socket a = connect(c.port, io);
    tcp::socket b = connect(c.port, io);
    // Both held open (idle, mid-nothing); the third gets one 503 and is closed.
    auto res = call(c.port, "GET", "/healthz");
    EXPECT_EQ(res.result_int(), 503);
    a.close();
    b.close();
    // Once they are gone the next one is served (their release is seen within a few tries).
    unsigned status = 0;
    for (int i = 0; i < 50 && status != 200; ++i) {
        status = call(c.port, "GET", "/healthz").result_int();
        if (status != 200) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
    }
    EXPECT_EQ(status, 200U);
}

TEST(HttpServer, EventsStreamAsServerSentEvents) {
    Console c;
    asio::io_context io;
    tcp::socket s = connect(c.port, io);
    asio::write(s, asio::buffer(std::string{"GET /api/v1/events HTTP/1.1\r\nHost: x\r\n"
                                            "Authorization: Bearer V\r\n\r\n"}));
    asio::streambuf buf;
    asio::read_until(s, buf, "\r\n\r\n");
    // Subscribed once the head is out; then two events from the daemon's side.
    ASSERT_EQ(c.on_loop([&] { return c.backend.sinks.size(); }), 1U);
    c.on_loop([&] {
        for (auto& [id, sink] : c.backend.sinks) {
            sink("progress", "{\"class\":\"EVENT\",\"kind\":\"progress\",\"percent\":5}\n");
            sink("reading", "{\"class\":\"EVENT\",\"kind\":\"reading\",\"index\":0}\n");
        }
        return 0;
    });
    asio::read_until(s, buf, "\"index\":0}\n\n");
    std::string text{asio::buffers_begin(buf.data()), asio::buffers_end(buf.data())};
    EXPECT_NE(text.find("HTTP/1.1 200 OK\r\n"), std::string::npos);
    EXPECT_NE(text.find("Content-Type: text/event-stream"), std::string::npos);
    EXPECT_NE(text.find("event: progress\ndata: {\"class\":\"EVENT\",\"kind\":\"progress\","
                        "\"percent\":5}\n\nevent: reading\n"),
              std::string::npos)
        << text;
    // The client goes: the subscription ends with it.
    s.close();
    std::size_t left = 1;
    for (int i = 0; i < 100 && left != 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        left = c.on_loop([&] { return c.backend.sinks.size(); });
    }
    EXPECT_EQ(left, 0U);
    EXPECT_EQ(call(c.port, "GET", "/api/v1/events?session=missing", "V").result_int(), 404);
}

TEST(HttpServer, TlsServesTheSameRoutes) {
    test::TempDir dir;
    const auto cert = dir.path() / "cert.pem";
    const auto key = dir.path() / "key.pem";
    const std::string cmd =
        "openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes "
        "-days 1 -subj /CN=127.0.0.1 -keyout " +
        key.string() + " -out " + cert.string() + " 2>/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    HttpConfig cfg;
    cfg.tls = TlsFiles{cert, key};
    Console c(cfg);
    asio::io_context io;
    asio::ssl::context ctx(asio::ssl::context::tls_client);
    ctx.load_verify_file(cert.string());
    ctx.set_verify_mode(asio::ssl::verify_peer);
    beast::ssl_stream<beast::tcp_stream> s(io, ctx);
    beast::get_lowest_layer(s).connect({asio::ip::make_address("127.0.0.1"), c.port});
    s.handshake(asio::ssl::stream_base::client);
    bh::request<bh::empty_body> req{bh::verb::get, "/api/v1/status", 11};
    req.set(bh::field::host, "127.0.0.1");
    req.set(bh::field::authorization, "Bearer V");
    bh::write(s, req);
    beast::flat_buffer buf;
    bh::response<bh::string_body> res;
    bh::read(s, buf, res);
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(Json::parse(res.body()), (Json{{"ok", true}, {"verb", "status"}}));
    // Plain HTTP to the TLS port is a failed handshake, never a reply with data.
    asio::io_context io2;
    tcp::socket plain = connect(c.port, io2);
    asio::write(plain, asio::buffer(std::string{"GET /api/v1/status HTTP/1.1\r\n\r\n"}));
    beast::flat_buffer b2;
    bh::response<bh::string_body> r2;
    beast::error_code ec;
    bh::read(plain, b2, r2, ec);
    EXPECT_TRUE(ec);
}

TEST(HttpServer, ABadTlsFileIsNamed) {
    asio::io_context io;
    FakeBackend b;
    HttpConfig cfg;
    cfg.port = 0;
    cfg.tls = TlsFiles{"/nonexistent/cert.pem", "/nonexistent/key.pem"};
    HttpServer s(io, cfg, b);
    const auto r = s.listen();
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().describe().find("/nonexistent/cert.pem"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal::http

namespace gyrocal::http {
namespace {

TEST(HttpServer, AClientOutsideAllowIsClosedUnanswered) {
    HttpConfig cfg;
    cfg.allow = {"10.0.0.0/8", "fd00::/8"};  // 127.0.0.1 is in neither
    Console c(cfg);
    asio::io_context io;
    tcp::socket s = connect(c.port, io);
    asio::write(s, asio::buffer(std::string{"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"}));
    std::array<char, 64> buf{};
    beast::error_code ec;
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    EXPECT_EQ(n, 0U);
    EXPECT_TRUE(ec == asio::error::eof || ec == asio::error::connection_reset) << ec.message();
}

}  // namespace
}  // namespace gyrocal::http
