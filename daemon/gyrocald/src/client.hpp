#pragma once
// A client of the control socket (transport.cpp): its socket, its line framing, its queue of
// replies and events, and the flags of its back-pressure. On the event loop only.

#include <array>
#include <chrono>
#include <deque>
#include <optional>
#include <string>

#include "gyrocal/control/line_assembler.hpp"
#include "gyrocal/daemon/server.hpp"

namespace gyrocal::daemon {

// Replies a client may have queued before the daemon stops reading its further requests until
// it reads (back-pressure, as TCP's window does); the hard caps are ClientLimits'.
inline constexpr std::size_t kReadPauseBytes = 1U << 20U;

struct Server::Client {
    explicit Client(boost::asio::local::stream_protocol::socket s) : socket(std::move(s)) {}
    boost::asio::local::stream_protocol::socket socket;
    control::LineAssembler lines;
    std::array<char, 4096> buffer{};
    struct Line {
        std::string text;
        bool event = false;
    };
    std::deque<Line> out;
    std::deque<control::Frame> pending;  // lines received, not yet handled (back-pressure)
    std::size_t queued = 0;              // bytes in `out`
    std::size_t queued_events = 0;       // of which events (the subscriber limit counts these)
    bool eof = false;      // the client has sent all it will; close once everything is answered
    bool reading = false;  // a read is armed
    bool paused = false;   // not read until it reads its replies
    bool busy = false;     // a reply is being prepared off the loop (start); the rest waits
    bool writing = false;
    bool subscribed = false;
    std::optional<std::string> filter;  // one session's events, or all
    bool closed = false;
    std::chrono::steady_clock::time_point last_active = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point line_started{};  // first byte of an unfinished line
    std::string peer;  // "uid 1000 (pid 4242)", from SO_PEERCRED, for the log
};

}  // namespace gyrocal::daemon
