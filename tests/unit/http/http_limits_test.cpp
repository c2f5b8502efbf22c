// Nobody can lock the console (issue 30 item 6): event streams that never read, from one token
// or many, and clients that never finish their header leave /healthz answering within 1 s for
// anyone else; a refused client reads its 503; a Transfer-Encoding the server does not frame
// as a proxy would is a 400, never a second request.
#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/read.hpp>
#include <chrono>
#include <future>
#include <thread>

#include "http_fixture.hpp"

namespace gyrocal::http {
namespace {

using namespace gyrocal::http::testing;
using namespace std::chrono_literals;

// A socket from its own loopback address (127.0.0.N): as many "clients" as the test wants.
tcp::socket connect_from(std::uint16_t port, asio::io_context& io, int n) {
    tcp::socket s(io);
    s.open(tcp::v4());
    s.bind({asio::ip::make_address_v4(
                static_cast<std::uint32_t>((127U << 24U) + 16U + static_cast<std::uint32_t>(n))),
            0});
    s.connect({asio::ip::make_address("127.0.0.1"), port});
    return s;
}

// GET /healthz from 127.0.0.1, answered within `limit` (the status, or 0 when it was not).
unsigned healthz_within(std::uint16_t port, std::chrono::milliseconds limit) {
    auto f = std::async(std::launch::async, [port] {
        asio::io_context io;
        tcp::socket s(io);
        beast::error_code ec;
        s.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
        if (ec) {
            return 0U;
        }
        asio::write(s,
                    asio::buffer(std::string{"GET /healthz HTTP/1.1\r\nHost: x\r\n"
                                             "Connection: close\r\n\r\n"}),
                    ec);
        beast::flat_buffer buf;
        bh::response<bh::string_body> res;
        bh::read(s, buf, res, ec);
        return ec ? 0U : res.result_int();
    });
    if (f.wait_for(limit) != std::future_status::ready) {
        f.wait();  // it must end for the test to; its late answer still counts as a failure
        return 0;
    }
    return f.get();
}

// The status line of what the server sent (or "" when it sent nothing before closing).
std::string status_line(tcp::socket& s) {
    std::string text(4096, '\0');
    beast::error_code ec;
    std::size_t got = 0;
    while (got < text.size()) {
        const std::size_t n = s.read_some(asio::buffer(text.data() + got, text.size() - got), ec);
        got += n;
        if (ec || text.find("\r\n") < got) {
            break;
        }
    }
    text.resize(got);
    return text.substr(0, text.find("\r\n"));
}

std::string events_request(const std::string& token) {
    return "GET /api/v1/events HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + token + "\r\n\r\n";
}

// 64 clients, each from its own address, open an event stream with one view token and never
// read it: only max_streams_per_token (4) are held, the others are told 429; the daemon's
// events keep coming; /healthz answers within 1 s throughout.
TEST(HttpLimits, SixtyFourStreamsThatNeverReadFromOneTokenCannotLockTheConsole) {
    Console c;  // the defaults: 32 connections, 16 streams, 4 per token and per address
    asio::io_context io;
    std::vector<tcp::socket> streams;
    for (int i = 0; i < 64; ++i) {
        streams.push_back(connect_from(c.port, io, i));
        asio::write(streams.back(), asio::buffer(events_request("V")));
    }
    // Fill what the held streams' sockets take, as a busy session would.
    const std::string event(16 * 1024, 'x');
    for (int round = 0; round < 20; ++round) {
        c.on_loop([&] {
            for (auto& [id, sink] : c.backend.sinks) {
                sink("reading", event);
            }
            return 0;
        });
        EXPECT_EQ(healthz_within(c.port, 1000ms), 200U) << "round " << round;
    }
    EXPECT_LE(c.on_loop([&] { return c.backend.sinks.size(); }), 4U);
    // The refused ones read why: 429, not a reset.
    // (Past the 32 connections, a client still waiting for its header when another came may
    // have been closed unanswered to make room: at least the 28 beside the 4 held read a 429.)
    int too_many = 0;
    for (auto& s : streams) {
        const std::string line = status_line(s);
        too_many += line.find(" 429 ") != std::string::npos ? 1 : 0;
    }
    EXPECT_GE(too_many, 28);
}

// 64 view tokens, 64 addresses, a stream each, none read: the streams stop at max_streams (16),
// below the connections' total, so requests still have room.
TEST(HttpLimits, StreamsOfManyTokensStopBelowTheConnectionTotal) {
    Console c;
    asio::io_context io;
    std::vector<tcp::socket> streams;
    for (int i = 0; i < 64; ++i) {
        streams.push_back(connect_from(c.port, io, i));
        asio::write(streams.back(), asio::buffer(events_request("V-" + std::to_string(i))));
        if (i % 8 == 7) {
            EXPECT_EQ(healthz_within(c.port, 1000ms), 200U) << "after " << i + 1 << " streams";
        }
    }
    EXPECT_EQ(healthz_within(c.port, 1000ms), 200U);
    EXPECT_EQ(c.on_loop([&] { return c.backend.sinks.size(); }), 16U);
    EXPECT_EQ(call(c.port, "GET", "/api/v1/status", "V").result_int(), 200);
}

// 64 clients that open a connection, send part of a header and then nothing, and come back as
// soon as they are closed: each costs header_s, the longest-waiting gives its place to a new
// client, and /healthz answers within 1 s throughout.
TEST(HttpLimits, SixtyFourSlowHeaderClientsCannotLockTheConsole) {
    HttpConfig cfg;
    cfg.header_s = 1.5;
    Console c(cfg);
    std::atomic<bool> stop{false};
    std::atomic<int> reconnects{0};
    std::thread attackers([&] {
        asio::io_context io;
        std::vector<std::optional<tcp::socket>> socks(64);
        const auto open = [&](int i) {
            beast::error_code ec;
            socks[static_cast<std::size_t>(i)].emplace(connect_from(c.port, io, i));
            auto& s = *socks[static_cast<std::size_t>(i)];
            asio::write(s, asio::buffer(std::string{"GET /api/v1/status HTTP/1.1\r\nHost: x\r\n"}),
                        ec);
            s.non_blocking(true);
        };
        for (int i = 0; i < 64; ++i) {
            open(i);
        }
        while (!stop) {
            for (int i = 0; i < 64; ++i) {
                auto& s = *socks[static_cast<std::size_t>(i)];
                std::array<char, 512> buf{};
                beast::error_code ec;
                const std::size_t n = s.read_some(asio::buffer(buf), ec);
                if (ec == asio::error::would_block) {
                    // Still held: one more header byte now and then, never the end of it.
                    asio::write(s, asio::buffer(std::string{"X"}), ec);
                    continue;
                }
                (void)n;
                ++reconnects;
                open(i);
            }
            std::this_thread::sleep_for(100ms);
        }
    });
    std::this_thread::sleep_for(200ms);
    const auto until = std::chrono::steady_clock::now() + 4s;  // past two header deadlines
    int probes = 0;
    while (std::chrono::steady_clock::now() < until) {
        EXPECT_EQ(healthz_within(c.port, 1000ms), 200U) << "probe " << probes;
        ++probes;
        std::this_thread::sleep_for(100ms);
    }
    stop = true;
    attackers.join();
    EXPECT_GE(probes, 20);
    EXPECT_GT(reconnects.load(), 32);  // the attackers were closed and came back, many times
}

// Past every slot a client reads its 503 (a lingering close, not a reset); a reserved slot
// serves /healthz but nothing else.
TEST(HttpLimits, RefusedClientsReadTheir503AndTheReservedSlotServesHealthzOnly) {
    HttpConfig cfg;
    cfg.max_connections = 1;
    cfg.reserved_connections = 1;
    Console c(cfg);
    asio::io_context io;
    // The one general slot: an event stream (no longer waiting for a header: not evicted).
    tcp::socket stream = connect_from(c.port, io, 1);
    asio::write(stream, asio::buffer(events_request("V")));
    EXPECT_EQ(status_line(stream), "HTTP/1.1 200 OK");
    // The reserved slot: /healthz yes, the API no.
    EXPECT_EQ(call(c.port, "GET", "/healthz").result_int(), 200);
    const auto res = call(c.port, "GET", "/api/v1/status", "V");
    EXPECT_EQ(res.result_int(), 503);
    EXPECT_EQ(code_of(res), "busy");
    // The reserved slot held by a silent client: the next one reads its 503, with its request
    // (and more) sent and unread by the server.
    tcp::socket silent = connect_from(c.port, io, 2);
    std::this_thread::sleep_for(100ms);
    for (int i = 0; i < 5; ++i) {
        tcp::socket late = connect_from(c.port, io, 3 + i);
        beast::error_code ec;
        asio::write(late,
                    asio::buffer("GET /api/v1/status HTTP/1.1\r\nHost: x\r\n" +
                                 std::string(2000, 'a') + "\r\n"),
                    ec);
        EXPECT_EQ(status_line(late), "HTTP/1.1 503 Service Unavailable") << "client " << i;
    }
}

// A Transfer-Encoding other than chunked alone is a 400 and closes the connection; what a
// proxy would take for its body never runs as a request.
TEST(HttpLimits, OnlyChunkedIsATransferEncoding) {
    Console c;
    const std::string smuggled = "GET /api/v1/status HTTP/1.1\r\nHost: x\r\n\r\n";
    for (const std::string coding : {"gzip", "chunked, gzip", "identity",
                                     "chunked\r\n"
                                     "Transfer-Encoding: "
                                     "chunked"}) {
        const std::string raw =
            "POST /api/v1/sessions/S1/pause HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer C\r\n"
            "Content-Type: application/json\r\nTransfer-Encoding: " +
            coding + "\r\n\r\n0\r\n\r\n" + smuggled;
        const auto res = send_raw(c.port, raw);
        EXPECT_EQ(res.result_int(), 400) << coding;
        EXPECT_EQ(code_of(res), "bad_request") << coding;
    }
    // chunked beside a Content-Length: which one frames the body is the smuggler's question.
    auto res = send_raw(c.port,
                        "POST /api/v1/sessions/S1/pause HTTP/1.1\r\nHost: x\r\nAuthorization: "
                        "Bearer C\r\nContent-Type: application/json\r\nContent-Length: 2\r\n"
                        "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n");
    EXPECT_EQ(res.result_int(), 400);
    EXPECT_TRUE(c.backend.lines.empty());  // nothing, smuggled or not, reached the daemon
    // chunked alone is read as it should be.
    res = send_raw(c.port,
                   "POST /api/v1/sessions/S1/pause HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer "
                   "C\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n"
                   "Connection: close\r\n\r\n2\r\n{}\r\n0\r\n\r\n");
    EXPECT_EQ(res.result_int(), 200);
    EXPECT_EQ(c.backend.lines.size(), 1U);
}

}  // namespace
}  // namespace gyrocal::http
