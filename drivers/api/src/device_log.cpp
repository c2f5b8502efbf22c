#include "gyrocal/api/device_log.hpp"

#include <spdlog/logger.h>
#include <spdlog/sinks/base_sink.h>

#include <cctype>
#include <map>
#include <mutex>

#include "gyrocal/api/plugin.hpp"

namespace gyrocal::drivers {

namespace {

using spdlog::details::log_msg;

// Keys in one window beyond which every new key shares one entry: a device whose lines all
// differ (in more than digits) is limited too, and the table stays small.
constexpr std::size_t kMaxKeys = 256;
constexpr const char* kOtherKey = "";  // no real key is empty: it holds the level

class RateLimitedSink final : public spdlog::sinks::base_sink<std::mutex> {
  public:
    RateLimitedSink(std::vector<spdlog::sink_ptr> targets, LogRateLimit limit, const Clock& clock)
        : targets_(std::move(targets)), limit_(limit), clock_(clock) {}
    RateLimitedSink(const RateLimitedSink&) = delete;
    RateLimitedSink& operator=(const RateLimitedSink&) = delete;

    // What was held back is said before the sink goes, whatever is left of its window.
    ~RateLimitedSink() override {
        try {
            const std::lock_guard<std::mutex> lock(mutex_);
            summarise(clock_.now(), true);
        } catch (...) {  // a target that cannot write (a full disk) must not end the program
        }
    }

  protected:
    void sink_it_(const log_msg& msg) override {
        const Clock::time_point now = clock_.now();
        summarise(now, false);
        std::string key = std::to_string(static_cast<int>(msg.level)) + '\x1f' +
                          std::string{msg.logger_name.data(), msg.logger_name.size()} + '\x1f' +
                          log_line_shape({msg.payload.data(), msg.payload.size()});
        auto it = entries_.find(key);
        if (it == entries_.end()) {
            if (entries_.size() >= kMaxKeys) {
                key = kOtherKey;
                it = entries_.find(key);
            }
            if (it == entries_.end()) {
                it = entries_.emplace(std::move(key), Entry{}).first;
                it->second.start = now;
            }
        }
        Entry& e = it->second;
        if (e.passed < limit_.lines) {
            ++e.passed;
            forward(msg);
            return;
        }
        ++e.held;
        e.level = msg.level;
        e.logger.assign(msg.logger_name.data(), msg.logger_name.size());
        e.last.assign(msg.payload.data(), msg.payload.size());
    }

    void flush_() override {
        summarise(clock_.now(), false);
        for (const auto& t : targets_) {
            t->flush();
        }
    }

  private:
    struct Entry {
        Clock::time_point start;  // of the key's window
        std::size_t passed = 0;
        std::size_t held = 0;
        spdlog::level::level_enum level = spdlog::level::info;  // of the last held back
        std::string logger;
        std::string last;
    };

    // Ends every window that has passed (with `all`, every window), saying what each held back.
    void summarise(Clock::time_point now, bool all) {
        for (auto it = entries_.begin(); it != entries_.end();) {
            const Entry& e = it->second;
            if (!all && now - e.start < limit_.window) {
                ++it;
                continue;
            }
            if (e.held > 0) {
                const double window_s = std::chrono::duration<double>(limit_.window).count();
                const std::string text =
                    fmt::format("suppressed {} {} in {:g} s; the last: {}", e.held,
                                it->first == kOtherKey ? "lines of other kinds" : "similar lines",
                                window_s, e.last);
                forward(log_msg{e.logger, e.level, text});
            }
            it = entries_.erase(it);
        }
    }

    void forward(const log_msg& msg) {
        for (const auto& t : targets_) {
            if (t->should_log(msg.level)) {
                t->log(msg);
            }
        }
    }

    std::vector<spdlog::sink_ptr> targets_;
    LogRateLimit limit_;
    const Clock& clock_;
    std::map<std::string, Entry> entries_;
};

}  // namespace

std::string log_line_shape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    bool in_digits = false;
    for (const char c : text) {
        const bool digit = std::isdigit(static_cast<unsigned char>(c)) != 0;
        if (!digit) {
            out += c;
        } else if (!in_digits) {
            out += '#';
        }
        in_digits = digit;
    }
    return out;
}

std::shared_ptr<spdlog::sinks::sink> make_rate_limited_sink(std::vector<spdlog::sink_ptr> targets,
                                                            LogRateLimit limit,
                                                            const Clock& clock) {
    return std::make_shared<RateLimitedSink>(std::move(targets), limit, clock);
}

std::shared_ptr<spdlog::logger> make_device_logger(const std::shared_ptr<spdlog::logger>& parent,
                                                   std::string_view name, LogRateLimit limit,
                                                   const Clock& clock) {
    if (!parent) {
        auto none = std::make_shared<spdlog::logger>(std::string{name});
        none->set_level(spdlog::level::off);  // no sinks: nothing is even formatted
        return none;
    }
    std::string full =
        parent->name().empty() ? std::string{name} : parent->name() + "." + std::string{name};
    auto child = std::make_shared<spdlog::logger>(
        std::move(full), make_rate_limited_sink(parent->sinks(), limit, clock));
    child->set_level(parent->level());
    child->flush_on(parent->flush_level());
    return child;
}

std::shared_ptr<spdlog::logger> HostContext::logger(std::string_view name) const {
    if (clock == nullptr) {
        // A host that lends no clock (a test's): the rate limit goes by real time.
        static const RealClock real;
        return make_device_logger(log, name, log_limit, real);
    }
    return make_device_logger(log, name, log_limit, *clock);
}

}  // namespace gyrocal::drivers
