#pragma once
// A scripted gyrocald for the client's tests: a thread listening on a Unix socket in a fresh
// temporary directory. Each connection gets the banner, then every request line is recorded
// (as JSON) and answered with the next exchange of the script, in order over all connections.
// Lines of an exchange that carry "ok" and no "id" are replies and get the request's id; other
// lines (events, replies with an id of their own) are sent as they are. An exchange with no
// lines is silence, for the timeout tests.

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/control/wire.hpp"
#include "temp_file.hpp"

namespace gyrocal::test {

using control::Json;

struct Exchange {
    std::string verb;         // the verb the request must name
    std::vector<Json> lines;  // what the daemon sends back
};

// {"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":0}
std::string good_banner();

// A success reply with `body`'s fields; an error reply; an event.
Json ok(const Json& body = Json::object());
Json error_reply(const std::string& code, const std::string& message);
Json event(const std::string& session, const std::string& kind,
           const Json& fields = Json::object());

class FakeDaemon {
  public:
    explicit FakeDaemon(std::vector<Exchange> script, std::string banner = good_banner());
    FakeDaemon(const FakeDaemon&) = delete;
    FakeDaemon& operator=(const FakeDaemon&) = delete;
    ~FakeDaemon();

    std::string socket_path() const { return path_; }
    // Every request received, in order.
    std::vector<Json> requests() const;
    // What went against the script: a wrong verb, a request past its end, a non-JSON line.
    std::vector<std::string> problems() const;
    // Connections accepted so far.
    int connections() const { return connections_.load(); }

  private:
    void serve();
    void serve_connection(int fd);
    void answer(int fd, const std::string& line);

    TempDir dir_;
    std::string path_;
    std::string banner_;
    std::vector<Exchange> script_;
    std::size_t next_ = 0;  // the server thread's only
    int listen_fd_ = -1;
    std::atomic<bool> stop_{false};
    std::atomic<int> connections_{0};
    mutable std::mutex mutex_;
    std::vector<Json> requests_;
    std::vector<std::string> problems_;
    std::thread thread_;
};

}  // namespace gyrocal::test
