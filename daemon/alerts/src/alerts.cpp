#include "gyrocal/alerts/alerts.hpp"

#include <spdlog/spdlog.h>

#include <ctime>

#include "gyrocal/alerts/delivery.hpp"

namespace gyrocal::alerts {

namespace {

// UTC with milliseconds, as the journal writes its wall times: 2026-01-05T10:00:00.123Z.
std::string utc_now() {
    const auto now = std::chrono::system_clock::now();
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch());
    const std::time_t secs = static_cast<std::time_t>(ms.count() / 1000);
    std::tm tm{};
    ::gmtime_r(&secs, &tm);
    char buf[32];
    const auto n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    return std::string(buf, n) + "." + fmt::format("{:03d}", ms.count() % 1000) + "Z";
}

// The journal's event kinds that alert, by the alert's name (docs/console.md "Alerts").
std::optional<std::string> alert_kind(const std::string& event) {
    if (event == "suspend") {
        return "suspended";
    }
    if (event == "resume") {
        return "resumed";
    }
    if (event == "fault" || event == "broken") {
        return event;
    }
    if (event == "finish") {
        return "finished";
    }
    return std::nullopt;
}

std::string text(const Json& fields, const char* key) {
    const auto it = fields.find(key);
    return it != fields.end() && it->is_string() ? it->get<std::string>() : std::string{};
}

std::string minutes(double min) {
    return fmt::format("{:g} min", min);
}

}  // namespace

Alerts::Alerts(boost::asio::io_context& io, AlertsConfig config, Clock clock)
    : io_(io),
      config_(std::move(config)),
      clock_(std::move(clock)),
      debouncer_(config_.per_minute),
      commands_(std::make_unique<CommandRunner>(io)) {
    for (const auto& w : config_.webhooks) {
        webhooks_.push_back(std::make_unique<WebhookSender>(io_, w));
    }
}

Alerts::~Alerts() {
    stop();
}

void Alerts::on_event(const std::string& session, const std::string& kind, const Json& fields) {
    if (stopped_ || !fields.is_object()) {
        return;
    }
    const auto now = clock_();
    Watch& w = watches_[session];
    if (kind == "reading") {
        w.last_reading = now;
        w.stalled = false;
        return;
    }
    if (kind == "progress") {
        return;
    }
    if (kind == "state") {
        w.state = text(fields, "state");
        if (w.state == "running") {
            // The stall clock starts when the session (re)starts running: a suspension's
            // silence is not a stall.
            w.last_reading = now;
            w.stalled = false;
        } else {
            w.prompt.reset();  // a pause or a suspender withdraws the prompt
        }
        w.ended = w.state == "finished" || w.state == "aborted" || w.state == "broken";
        return;
    }
    if (kind == "prompt" && fields.contains("prompt_id")) {
        // The live prompt event (the journal's `prompt` has no prompt_id).
        w.prompt = Watch::Prompt{text(fields, "prompt_id"), text(fields, "text"), now, false};
        return;
    }
    if (kind == "confirm" || kind == "pause" || kind == "suspend" || kind == "fault" ||
        kind == "abort" || kind == "finish" || kind == "broken") {
        w.prompt.reset();
    }
    if (const auto a = alert_kind(kind)) {
        raise(session, *a, text(fields, "reason"), fields, now);
    }
}

void Alerts::tick(std::chrono::steady_clock::time_point now) {
    if (stopped_) {
        return;
    }
    const std::chrono::duration<double, std::ratio<60>> prompt_after{config_.prompt_after_min};
    const std::chrono::duration<double, std::ratio<60>> stall_after{config_.stall_after_min};
    for (auto& [session, w] : watches_) {
        if (w.prompt && !w.prompt->alerted && now - w.prompt->since >= prompt_after) {
            w.prompt->alerted = true;
            const double waited = std::chrono::duration<double>(now - w.prompt->since).count();
            raise(session, "prompt",
                  "prompt " + w.prompt->id + " has waited " + minutes(config_.prompt_after_min) +
                      " for the operator: " + w.prompt->text,
                  {{"prompt_id", w.prompt->id}, {"text", w.prompt->text}, {"waiting_s", waited}},
                  now);
        }
        if (w.state == "running" && !w.prompt && !w.stalled &&
            now - w.last_reading >= stall_after) {
            w.stalled = true;
            const double silent = std::chrono::duration<double>(now - w.last_reading).count();
            raise(session, "stall",
                  "no reading for " + minutes(config_.stall_after_min) + " in a running session",
                  {{"silent_s", silent}}, now);
        }
    }
    for (const auto& [session, held] : debouncer_.flush(now)) {
        deliver(summary(session, held));
    }
    // An ended session is forgotten once its window is empty and its summary out.
    for (auto it = watches_.begin(); it != watches_.end();) {
        if (it->second.ended) {
            debouncer_.forget_if_idle(it->first, now);
            if (!debouncer_.tracks(it->first)) {
                it = watches_.erase(it);
                continue;
            }
        }
        ++it;
    }
}

void Alerts::raise(const std::string& session, const std::string& kind, const std::string& reason,
                   const Json& fields, std::chrono::steady_clock::time_point now) {
    if (config_.on.count(kind) == 0) {
        return;
    }
    Json alert = {{"session", session}, {"kind", kind}};
    if (const auto t = fields.find("station_time_s"); t != fields.end() && t->is_number()) {
        alert["station_time_s"] = *t;
    }
    alert["reason"] = reason;
    alert["at"] = utc_now();
    for (const auto& [key, value] : fields.items()) {
        if (!alert.contains(key) && key != "class") {
            alert[key] = value;
        }
    }
    const auto d = debouncer_.admit(session, kind, now);
    if (d.summary) {
        deliver(summary(session, *d.summary));
    }
    if (d.send) {
        deliver(alert);
    } else {
        spdlog::debug("alerts: session {}: {} held back (at most {} a minute)", session, kind,
                      config_.per_minute);
    }
}

Json Alerts::summary(const std::string& session, const Debouncer::HeldBack& held) const {
    std::size_t total = 0;
    std::string list;
    for (const auto& [kind, n] : held) {
        total += n;
        list += (list.empty() ? "" : ", ") + kind + " " + std::to_string(n);
    }
    const double window_s = std::chrono::duration<double>(debouncer_.window()).count();
    return {{"session", session},
            {"kind", "summary"},
            {"reason", fmt::format("{} alerts held back (at most {} in {:g} s): {}", total,
                                   config_.per_minute, window_s, list)},
            {"at", utc_now()},
            {"held_back", held},
            {"window_s", window_s}};
}

void Alerts::deliver(const Json& alert) {
    // Replacement characters rather than an exception for invalid UTF-8 in a reason.
    const std::string body = alert.dump(-1, ' ', false, Json::error_handler_t::replace);
    spdlog::info("alerts: session {}: {}: {}", alert.value("session", ""), alert.value("kind", ""),
                 alert.value("reason", ""));
    for (auto& w : webhooks_) {
        w->send(body);
    }
    const CommandRunner::Alert a{alert.value("kind", ""), alert.value("session", ""),
                                 alert.value("reason", ""), body};
    for (const auto& c : config_.commands) {
        commands_->run(c, a);
    }
    sent_.push_back(alert);
    if (sent_.size() > kSentKept) {
        sent_.pop_front();
    }
}

void Alerts::stop() {
    if (stopped_) {
        return;
    }
    stopped_ = true;
    for (auto& w : webhooks_) {
        w->stop();
    }
    commands_->stop();
}

}  // namespace gyrocal::alerts
