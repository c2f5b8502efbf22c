#pragma once
// A blocking connection to gyrocald's control socket (notes/api.md), for the client verbs of
// the command line.
//
// Lifecycle: open() connects within the connect timeout, reads the version banner and refuses a
// daemon whose proto_major is not this build's; the connection is then ready, and request() may
// be called any number of times, one request at a time. request() sends one line and reads
// lines until the reply that carries its id; event lines that come in between are set aside for
// the caller or dropped. next_event() reads a subscription's events. No read waits longer than
// its timeout, so a silent daemon is an error and never a hang. One thread uses a connection;
// it owns its socket, so copy and move are deleted (hold it by unique_ptr).

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/result.hpp"
#include "gyrocal/control/banner.hpp"
#include "gyrocal/control/line_assembler.hpp"
#include "gyrocal/control/request.hpp"

namespace gyrocal::cli {

struct ConnectOptions {
    std::string socket_path;
    std::chrono::milliseconds connect_timeout{5000};  // connecting and reading the banner
    std::chrono::milliseconds read_timeout{10000};    // from a request to its reply
};

class ClientConnection {
    struct Passkey {
        explicit Passkey() = default;
    };

  public:
    // A reply may carry a whole certificate or raw data set, far above the daemon's request
    // limit.
    static constexpr std::size_t kMaxLineBytes = 256U * 1024 * 1024;

    // A ready connection, or why there is none: Errc::io when the socket cannot be reached (the
    // message names the path and what to check), Errc::timeout when no banner came,
    // Errc::protocol when the banner is malformed or announces another proto_major.
    static Result<std::unique_ptr<ClientConnection>> open(const ConnectOptions& options);

    ClientConnection(Passkey, int fd, ConnectOptions options);  // open() only
    ClientConnection(const ClientConnection&) = delete;
    ClientConnection& operator=(const ClientConnection&) = delete;
    ~ClientConnection();

    const control::Version& daemon_version() const { return version_; }

    // The reply object to `command` ({"id":…,"ok":true|false,…}: an error reply is a value
    // here, not an Error). Events read while waiting are appended to `events` when given.
    // Errc::timeout when no reply came within the read timeout, Errc::io when the daemon closed
    // the connection, Errc::protocol on a line that is neither a reply nor an event.
    Result<control::Json> request(const control::Command& command,
                                  std::vector<control::Json>* events = nullptr);

    // The next event line, waiting at most `timeout`: Errc::timeout when none came, Errc::io
    // when the daemon closed the connection. Replies read here (there should be none) are
    // skipped.
    Result<control::Json> next_event(std::chrono::milliseconds timeout);

  private:
    using Clock = std::chrono::steady_clock;

    Result<std::string> read_line(Clock::time_point deadline);
    Result<void> write_all(const std::string& bytes, Clock::time_point deadline);

    int fd_;
    ConnectOptions options_;
    control::Version version_;
    control::LineAssembler assembler_;
    std::vector<std::string> lines_;  // complete lines read but not yet consumed, oldest first
    long long next_id_ = 1;
};

}  // namespace gyrocal::cli
