// `gyrocal watch SESSION`: a live progress bar until the session ends; `gyrocal subscribe`: the
// raw event lines.

#include <cmath>
#include <cstdio>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

constexpr int kBarWidth = 30;

std::string get(const Json& object, const char* name) {
    if (!object.is_object()) {
        return "-";
    }
    const auto it = object.find(name);
    return it == object.end() ? std::string{"-"} : text_of(*it);
}

// Draws the progress bar and the event lines on standard error. On a terminal the bar is one
// line redrawn in place (lines for events are printed above it); elsewhere (a log file) it is
// one line per whole percent reached.
class Renderer {
  public:
    Renderer(std::string session, bool tty, std::ostream& err)
        : session_(std::move(session)), tty_(tty), err_(err) {}

    void progress(const Json& event) {
        const double percent = event.value("percent", 0.0);
        const int whole = static_cast<int>(std::floor(std::clamp(percent, 0.0, 100.0)));
        const int filled = whole * kBarWidth / 100;
        std::string bar(static_cast<std::size_t>(filled), '#');
        bar.resize(kBarWidth, '.');
        char head[64];
        std::snprintf(head, sizeof head, "[%s] %3d%%", bar.c_str(), whole);
        bar_ = std::string{head} + "  run " +
               run_of(event.value("run", Json{}), event.value("runs", Json{})) + "  readings " +
               get(event, "readings") + "/" + get(event, "readings_total") + "  ETA " +
               format_hms(event.value("eta_s", Json{}));
        if (const auto step = get(event, "step"); step != "-") {
            bar_ += "  " + step;
        }
        if (tty_) {
            err_ << "\r\033[K" << bar_ << std::flush;
            shown_ = true;
        } else if (whole != last_whole_) {
            err_ << bar_ << "\n";
        }
        last_whole_ = whole;
    }

    // A line for an event, above the bar.
    void line(const std::string& text) {
        if (tty_ && shown_) {
            err_ << "\r\033[K";
        }
        err_ << text << "\n";
        if (tty_ && shown_) {
            err_ << bar_ << std::flush;
        }
    }

    void finish() {
        if (tty_ && shown_) {
            err_ << "\n";
            shown_ = false;
        }
    }

  private:
    std::string session_;
    bool tty_;
    std::ostream& err_;
    std::string bar_;
    bool shown_ = false;
    int last_whole_ = -1;
};

struct Ending {
    std::string state;
    std::string reason;
};

std::optional<Ending> final_of_status(const Json& body) {
    const Json status = body.value("session", Json::object());
    const std::string state = get(status, "state");
    if (!is_final_state(state)) {
        return std::nullopt;
    }
    const std::string reason = get(status, "reason");
    return Ending{state, reason == "-" ? std::string{} : reason};
}

// One event of the watched session: rendered, and its ending when it ends the session.
std::optional<Ending> handle(const Json& event, const std::string& session, Renderer& renderer) {
    if (event.value("session", std::string{}) != session) {
        return std::nullopt;
    }
    const std::string kind = event.value("kind", std::string{});
    std::string reason = get(event, "reason");
    if (reason == "-") {
        reason.clear();
    }
    const auto with_reason = [&reason](std::string text) {
        return reason.empty() ? text : text + ": " + reason;
    };
    if (kind == "progress") {
        renderer.progress(event);
    } else if (kind == "prompt") {
        std::string prompt_id;
        for (const char* key : {"prompt_id", "id"}) {
            if (const auto it = event.find(key); it != event.end() && it->is_string()) {
                prompt_id = it->get<std::string>();
            }
        }
        renderer.line(with_reason("prompt"));
        renderer.line("  confirm with: gyrocal confirm " + session +
                      (prompt_id.empty() ? "" : " --prompt " + prompt_id));
    } else if (kind == "suspend") {
        renderer.line(with_reason("suspended"));
    } else if (kind == "resume") {
        renderer.line(with_reason("resumed"));
    } else if (kind == "pause") {
        renderer.line(with_reason("paused"));
    } else if (kind == "fault") {
        renderer.line(with_reason("fault"));
    } else if (kind == "confirm") {
        renderer.line(with_reason("confirmed"));
    } else if (kind == "finish") {
        return Ending{"finished", reason};
    } else if (kind == "abort") {
        return Ending{"aborted", reason};
    } else if (kind == "broken") {
        return Ending{"broken", reason};
    } else if (kind == "state") {
        const std::string state = get(event, "state");
        if (is_final_state(state)) {
            return Ending{state, reason};
        }
    }
    return std::nullopt;
}

int report_ending(const std::string& session, const Ending& ending, Renderer& renderer,
                  std::ostream& out) {
    renderer.finish();
    out << "session " << session << ": " << ending.state
        << (ending.reason.empty() ? "" : " (" + ending.reason + ")") << "\n";
    return ending.state == "finished" ? kExitOk : kExitFailure;
}

}  // namespace

int watch_command(const std::string& session, const ClientOptions& options, std::ostream& out,
                  std::ostream& err) {
    Renderer renderer{session, options.err_is_tty, err};
    auto connection = connect(options, err);
    if (!connection) {
        return kExitUnreachable;
    }
    // A session that has already ended has nothing to watch.
    Json body;
    if (const int code = exchange(*connection, control::StatusRequest{session}, body, err);
        code != kExitOk) {
        return code;
    }
    if (const auto ending = final_of_status(body)) {
        return report_ending(session, *ending, renderer, out);
    }
    std::vector<Json> events;
    if (const int code =
            exchange(*connection, control::SubscribeRequest{session}, body, err, &events);
        code != kExitOk) {
        return code;
    }
    // The session may have ended between the first status and the subscription, and then no
    // event would ever come: ask once more now that no event can be missed.
    if (const int code = exchange(*connection, control::StatusRequest{session}, body, err, &events);
        code != kExitOk) {
        return code;
    }
    std::optional<Ending> from_status = final_of_status(body);
    std::size_t next = 0;
    for (;;) {
        for (; next < events.size(); ++next) {
            if (const auto ending = handle(events[next], session, renderer)) {
                return report_ending(session, *ending, renderer, out);
            }
        }
        events.clear();
        next = 0;
        if (from_status) {
            return report_ending(session, *from_status, renderer, out);
        }
        auto event = connection->next_event(options.timeout);
        if (event) {
            events.push_back(std::move(event).value());
            continue;
        }
        if (event.error().code != Errc::timeout) {
            renderer.finish();
            err << "gyrocal: watch " << session << ": " << event.error().message << "\n";
            return kExitFailure;
        }
        // Quiet for a while (a long dwell, a pause): check the session is still going.
        if (const int code =
                exchange(*connection, control::StatusRequest{session}, body, err, &events);
            code != kExitOk) {
            renderer.finish();
            return code;
        }
        from_status = final_of_status(body);
    }
}

int subscribe_command(const std::optional<std::string>& session, const ClientOptions& options,
                      std::ostream& out, std::ostream& err) {
    control::SubscribeRequest subscribe;
    subscribe.session = session;
    auto connection = connect(options, err);
    if (!connection) {
        return kExitUnreachable;
    }
    Json body;
    std::vector<Json> events;
    if (const int code = exchange(*connection, subscribe, body, err, &events); code != kExitOk) {
        return code;
    }
    for (const auto& event : events) {
        out << event.dump() << "\n";
    }
    out << std::flush;
    for (;;) {
        auto event = connection->next_event(options.timeout);
        if (event) {
            out << event.value().dump() << std::endl;
        } else if (event.error().code != Errc::timeout) {
            err << "gyrocal: subscribe: " << event.error().message << "\n";
            return kExitFailure;
        }
    }
}

}  // namespace gyrocal::cli
