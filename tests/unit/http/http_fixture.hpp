#pragma once
// The console's HTTP server over a fake backend, on 127.0.0.1, and the client calls its tests
// make (http_server_test.cpp, http_limits_test.cpp).

#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/http/http_server.hpp"

namespace gyrocal::http::testing {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace bh = beast::http;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;

// Answers from a table, as the daemon would; called on the server's loop only.
class FakeBackend : public Backend {
  public:
    std::optional<Principal> authenticate(std::string_view token) override {
        if (token == "V") {
            return Principal{"wall", Scope::view, "wall"};
        }
        if (token == "C") {
            return Principal{"bench", Scope::control, "Li Wei"};
        }
        if (token == "I") {  // a signatory's (issue 25)
            return Principal{"zhao", Scope::issue, "Zhao Min"};
        }
        if (token.substr(0, 2) == "V-") {  // a view token of its own name, V-1, V-2, …
            return Principal{std::string{token}, Scope::view, "wall"};
        }
        return std::nullopt;
    }
    void request(std::string line, std::function<void(std::string)> done) override {
        lines.push_back(line);
        const Json req = Json::parse(line);
        const std::string verb = req.at("verb");
        if (verb == "show" && req.at("session") == "missing") {
            done(R"({"id":1,"ok":false,"error":{"code":"not_found","message":"no session"}})");
        } else if (verb == "results") {
            done(R"({"id":1,"ok":true,"results":null,"raw_csv":"item,t_s\nBs,1\n"})");
        } else if (verb == "certificate") {
            done(R"({"id":1,"ok":true,"issued":false,"pdf_base64":"JVBERi0="})");  // "%PDF-"
        } else {
            done(Json{{"id", 1}, {"ok", true}, {"verb", verb}}.dump());
        }
    }
    std::size_t subscribe(const std::optional<std::string>& session,
                          std::function<bool(std::string_view, std::string_view)> sink,
                          std::string& error) override {
        if (session && *session == "missing") {
            error = R"({"id":null,"ok":false,"error":{"code":"not_found","message":"no session"}})";
            return 0;
        }
        sinks[next] = std::move(sink);
        return next++;
    }
    void unsubscribe(std::size_t id) override { sinks.erase(id); }
    std::string metrics() override { return "# HELP up Up.\n# TYPE up gauge\nup 1\n"; }

    std::vector<std::string> lines;
    std::map<std::size_t, std::function<bool(std::string_view, std::string_view)>> sinks;
    std::size_t next = 1;
};

// A server on its own thread; the test is the client.
class Console {
  public:
    explicit Console(HttpConfig config = {}) {
        config.host = "127.0.0.1";
        config.port = 0;
        server_ = std::make_unique<HttpServer>(io_, config, backend);
        auto r = server_->listen();
        EXPECT_TRUE(r) << (r ? "" : r.error().describe());
        port = server_->port();
        thread_ = std::thread([this] { io_.run(); });
    }
    // Runs `f` on the server's loop and waits for it.
    template <class F>
    auto on_loop(F f) {
        std::packaged_task<decltype(f())()> task(std::move(f));
        auto result = task.get_future();
        asio::post(io_, [&task] { task(); });
        return result.get();
    }
    ~Console() {
        on_loop([this] {
            server_->stop();
            return 0;
        });
        work_.reset();
        io_.stop();
        thread_.join();
    }
    FakeBackend backend;
    std::uint16_t port = 0;

  private:
    asio::io_context io_;
    std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work_{
        asio::make_work_guard(io_)};
    std::unique_ptr<HttpServer> server_;
    std::thread thread_;
};

inline tcp::socket connect(std::uint16_t port, asio::io_context& io) {
    tcp::socket s(io);
    s.connect({asio::ip::make_address("127.0.0.1"), port});
    return s;
}

inline bh::response<bh::string_body> send_raw(std::uint16_t port, std::string_view raw) {
    asio::io_context io;
    tcp::socket s = connect(port, io);
    asio::write(s, asio::buffer(raw));
    beast::flat_buffer buf;
    bh::response<bh::string_body> res;
    beast::error_code ec;
    bh::read(s, buf, res, ec);
    EXPECT_FALSE(ec) << ec.message();
    return res;
}

inline bh::response<bh::string_body> call(std::uint16_t port, std::string_view method,
                                          std::string_view target, std::string_view token = "",
                                          std::string_view body = "") {
    std::string raw = std::string{method} + " " + std::string{target} +
                      " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
    if (!token.empty()) {
        raw += "Authorization: Bearer " + std::string{token} + "\r\n";
    }
    if (!body.empty()) {
        raw += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
               "\r\n";
    }
    raw += "\r\n" + std::string{body};
    return send_raw(port, raw);
}

inline std::string code_of(const bh::response<bh::string_body>& res) {
    return Json::parse(res.body()).at("error").at("code");
}

}  // namespace gyrocal::http::testing
