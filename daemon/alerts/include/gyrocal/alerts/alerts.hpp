#pragma once
// The daemon's alerts for the unattended night (issue 13; docs/console.md "Alerts"). Fed every
// event the daemon broadcasts, it turns the configured ones into alerts (suspended, resumed, fault,
// broken, finished), raises two of its own from the clock (a prompt waiting longer than
// prompt_after_min, no reading for stall_after_min in a running session), rate-limits them per
// session (Debouncer) and hands each to every webhook and command.
//
// Lifecycle: made on the daemon's io_context when `alerts:` is configured; on_event() and
// tick() any number of times; stop() once. Every method is called on the loop's thread.

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gyrocal/alerts/config.hpp"
#include "gyrocal/alerts/debouncer.hpp"

namespace gyrocal::alerts {

class WebhookSender;
class CommandRunner;

// Ordered, as the session's events are: an alert's keys keep their order on the wire.
using Json = nlohmann::ordered_json;

class Alerts {
  public:
    using Clock = std::function<std::chrono::steady_clock::time_point()>;
    // `clock` times the prompt, stall and rate windows (tests pass a virtual one).
    Alerts(
        boost::asio::io_context& io, AlertsConfig config,
        Clock clock = [] { return std::chrono::steady_clock::now(); });
    ~Alerts();
    Alerts(const Alerts&) = delete;
    Alerts& operator=(const Alerts&) = delete;

    // An event as the control API broadcasts it ("Control API": the journal's kinds and the
    // live state, prompt, reading, progress).
    void on_event(const std::string& session, const std::string& kind, const Json& fields);
    // Twice a second: the prompt and stall alerts, and the summaries due.
    void tick(std::chrono::steady_clock::time_point now);
    void stop();

    // For tests: the last kSentKept alerts and summaries handed to delivery, in order.
    static constexpr std::size_t kSentKept = 1024;
    const std::deque<Json>& sent() const { return sent_; }

  private:
    struct Watch {
        std::string state;  // the last `state` event's
        std::chrono::steady_clock::time_point last_reading{};
        bool stalled = false;  // a stall alert went for this silence
        struct Prompt {
            std::string id, text;
            std::chrono::steady_clock::time_point since;
            bool alerted = false;
        };
        std::optional<Prompt> prompt;
        bool ended = false;
    };
    void raise(const std::string& session, const std::string& kind, const std::string& reason,
               const Json& fields, std::chrono::steady_clock::time_point now);
    void deliver(const Json& alert);
    Json summary(const std::string& session, const Debouncer::HeldBack& held) const;

    boost::asio::io_context& io_;
    AlertsConfig config_;
    Clock clock_;
    Debouncer debouncer_;
    std::map<std::string, Watch> watches_;
    std::vector<std::unique_ptr<WebhookSender>> webhooks_;
    std::unique_ptr<CommandRunner> commands_;
    std::deque<Json> sent_;
    bool stopped_ = false;
};

}  // namespace gyrocal::alerts
