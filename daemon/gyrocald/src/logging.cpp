#include "gyrocal/daemon/logging.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/rotating_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <mutex>

#include "gyrocal/control/text.hpp"

namespace gyrocal::daemon {

namespace {

// "%N": "<logger's name>: " on a device's line (the devices' loggers are named after their
// station and role, "bay-2.turntable": drivers::HostContext::logger), nothing on the daemon's
// own, whose logger has no name. Escaped like the message: a station is named by its file.
class SourceFlag final : public spdlog::custom_flag_formatter {
  public:
    void format(const spdlog::details::log_msg& msg, const std::tm& /*time*/,
                spdlog::memory_buf_t& dest) override {
        if (msg.logger_name.size() == 0) {
            return;
        }
        const std::string name =
            control::printable({msg.logger_name.data(), msg.logger_name.size()}) + ": ";
        dest.append(name.data(), name.data() + name.size());
    }
    std::unique_ptr<custom_flag_formatter> clone() const override {
        return std::make_unique<SourceFlag>();
    }
};

std::unique_ptr<spdlog::pattern_formatter> pattern_formatter(const std::string& pattern) {
    auto f = std::make_unique<spdlog::pattern_formatter>();
    f->add_flag<SourceFlag>('N').set_pattern(pattern);
    return f;
}

// Formats a line with its message's control characters escaped (control::printable): a name or
// a reason that came from a client or a file cannot end the line early and forge the next one,
// carry a "<0>" priority to journald, or send ESC sequences to whoever tails the log.
class EscapingFormatter final : public spdlog::formatter {
  public:
    explicit EscapingFormatter(std::string pattern)
        : pattern_(std::move(pattern)), inner_(pattern_formatter(pattern_)) {}

    void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
        const std::string_view payload{msg.payload.data(), msg.payload.size()};
        const std::string escaped = control::printable(payload);
        if (escaped.size() == payload.size()) {
            inner_->format(msg, dest);
            return;
        }
        spdlog::details::log_msg copy = msg;
        copy.payload = spdlog::string_view_t{escaped.data(), escaped.size()};
        inner_->format(copy, dest);
    }
    std::unique_ptr<spdlog::formatter> clone() const override {
        return std::make_unique<EscapingFormatter>(pattern_);
    }

  private:
    std::string pattern_;
    std::unique_ptr<spdlog::pattern_formatter> inner_;
};

// stderr lines "<3>message": journald's priority prefix (sd-daemon(3)).
class JournaldStderrSink final : public spdlog::sinks::base_sink<std::mutex> {
  protected:
    void sink_it_(const spdlog::details::log_msg& msg) override {
        int prio = 6;  // info
        switch (msg.level) {
            case spdlog::level::trace:
            case spdlog::level::debug:
                prio = 7;
                break;
            case spdlog::level::info:
                prio = 6;
                break;
            case spdlog::level::warn:
                prio = 4;
                break;
            case spdlog::level::err:
                prio = 3;
                break;
            case spdlog::level::critical:
                prio = 2;
                break;
            default:
                break;
        }
        spdlog::memory_buf_t formatted;
        formatter_->format(msg, formatted);
        std::fprintf(stderr, "<%d>%.*s", prio, static_cast<int>(formatted.size()),
                     formatted.data());
    }
    void flush_() override { std::fflush(stderr); }
};

}  // namespace

std::shared_ptr<spdlog::logger> make_logger(const LogConfig& config) {
    spdlog::sink_ptr sink;
    std::string pattern = "%Y-%m-%dT%H:%M:%S.%e %^%l%$ %N%v";
    if (config.sink == "journald") {
        sink = std::make_shared<JournaldStderrSink>();
        pattern = "%N%v";  // journald stamps the time and the level itself
    } else if (config.sink == "file") {
        sink = std::make_shared<spdlog::sinks::rotating_file_sink_mt>(
            config.file.string(), static_cast<std::size_t>(config.max_size_mb * 1024 * 1024),
            static_cast<std::size_t>(config.max_files));
    } else {
        sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    }
    // No name: the daemon's own lines carry none; a station's devices log under
    // "<station>.<role>" (station_log in server.cpp).
    auto logger = std::make_shared<spdlog::logger>("", sink);
    logger->set_formatter(std::make_unique<EscapingFormatter>(pattern));
    logger->set_level(spdlog::level::from_str(config.level));
    logger->flush_on(spdlog::level::info);
    spdlog::set_default_logger(logger);
    return logger;
}

std::shared_ptr<spdlog::logger> station_log(const std::string& station) {
    return spdlog::default_logger()->clone(station);
}

}  // namespace gyrocal::daemon
