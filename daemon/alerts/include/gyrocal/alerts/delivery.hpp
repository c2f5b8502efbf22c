#pragma once
// Where an alert goes (docs/console.md "Alerts"): a webhook (an HTTP/1.1 POST of its JSON) or a
// command (run without a shell, the alert in its environment). Both run on the daemon's event loop
// and never block it; neither throws: a failure is a log line. Boost.Beast stays in the .cpp.
//
// Lifecycle: made with the loop, send()/run() any number of times, stop() once (then further
// calls are ignored). Every method is called on the loop's thread.

#include <boost/asio/io_context.hpp>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "gyrocal/alerts/config.hpp"

namespace gyrocal::alerts {

inline constexpr std::size_t kMaxQueued = 256;  // per webhook, and for the commands together
inline constexpr int kMaxRetries = 2;           // a failed POST is tried at most 3 times
// Commands running at a time, and at most one of them for each alert kind and command: four
// hung `resumed` commands hold one slot, and the pager for `broken` starts at once (issue 30
// item 8). A command killed at its timeout gives its slot back then, reaped or not.
inline constexpr std::size_t kMaxRunning = 8;

// One webhook target: a bounded queue, one POST in flight, each bounded by timeout_s and
// retried at most twice (after 1 s, then 2 s); then the alert is dropped with a log line. A
// full queue drops its oldest alert.
class WebhookSender {
  public:
    WebhookSender(boost::asio::io_context& io, Webhook target);
    ~WebhookSender();
    WebhookSender(const WebhookSender&) = delete;
    WebhookSender& operator=(const WebhookSender&) = delete;

    void send(std::string json);
    void stop();
    // For tests: posts that got a 2xx answer, and alerts given up (retries spent or dropped).
    std::size_t delivered() const;
    std::size_t failed() const;

  private:
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

// The commands: each run is posix_spawn of the argv (no shell), stdin /dev/null, stdout and
// stderr the daemon's, in a process group of its own, with GYROCAL_ALERT_KIND, _SESSION,
// _REASON and _JSON in its environment. At most kMaxRunning run at a time, one per alert kind
// and command (the rest wait in a bounded queue, in order); one still running after timeout_s
// has its group killed and its slot freed. Reaped by a timer polling
// waitpid(WNOHANG), never blocking the loop.
class CommandRunner {
  public:
    struct Alert {
        std::string kind, session, reason, json;
    };
    explicit CommandRunner(boost::asio::io_context& io);
    ~CommandRunner();
    CommandRunner(const CommandRunner&) = delete;
    CommandRunner& operator=(const CommandRunner&) = delete;

    void run(const Command& command, const Alert& alert);
    // Kills what still runs (SIGKILL to each group) and reaps it.
    void stop();
    // For tests: runs ended (any way), and how many of those were killed at their timeout.
    std::size_t finished() const;
    std::size_t killed() const;
    std::size_t running() const;  // the slots in use: killed commands not yet reaped hold none

  private:
    struct Impl;
    std::shared_ptr<Impl> impl_;
};

}  // namespace gyrocal::alerts
