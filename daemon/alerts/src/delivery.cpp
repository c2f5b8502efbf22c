#include "gyrocal/alerts/delivery.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>
#include <cerrno>
#include <cstring>
#include <deque>
#include <optional>

extern char** environ;  // NOLINT: POSIX declares it nowhere else

namespace gyrocal::alerts {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

std::chrono::steady_clock::duration seconds(double s) {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(s));
}

// Rate-limited log of alerts dropped from a full queue (STYLE: rate-limit repeated errors).
struct DropLog {
    std::size_t dropped = 0;
    std::chrono::steady_clock::time_point last{};
    void note(const std::string& where) {
        ++dropped;
        const auto now = std::chrono::steady_clock::now();
        if (last == std::chrono::steady_clock::time_point{} ||
            now - last >= std::chrono::seconds(10)) {
            spdlog::error("alerts: {}: queue full ({} alerts), dropped the oldest ({} so far)",
                          where, kMaxQueued, dropped);
            last = now;
        }
    }
};

}  // namespace

// ---- webhooks ----

struct WebhookSender::Impl : std::enable_shared_from_this<Impl> {
    Impl(asio::io_context& io, Webhook t)
        : target(std::move(t)), resolver(io), socket(io), deadline(io), retry(io) {}

    Webhook target;
    tcp::resolver resolver;
    tcp::socket socket;
    asio::steady_timer deadline;  // one attempt's bound: resolve, connect, send, answer
    asio::steady_timer retry;
    std::deque<std::string> queue;
    std::optional<std::string> current;  // the alert being posted
    int attempt = 0;
    // Each attempt has its number; a handler of an attempt that already ended (timed out,
    // failed, stopped) finds another number and does nothing.
    std::uint64_t generation = 0;
    bool stopped = false;
    std::size_t delivered = 0;
    std::size_t failed = 0;
    DropLog drops;
    http::request<http::string_body> request;
    beast::flat_buffer buffer;
    std::optional<http::response_parser<http::string_body>> parser;

    void push(std::string json) {
        if (stopped) {
            return;
        }
        if (queue.size() >= kMaxQueued) {
            queue.pop_front();
            ++failed;
            drops.note("webhook " + target.url);
        }
        queue.push_back(std::move(json));
        next();
    }

    void next() {
        if (stopped || current || queue.empty()) {
            return;
        }
        current = std::move(queue.front());
        queue.pop_front();
        attempt = 0;
        try_once();
    }

    void end_attempt() {
        ++generation;
        boost::system::error_code ignored;
        resolver.cancel();
        socket.close(ignored);
        deadline.cancel();
    }

    void try_once() {
        const std::uint64_t gen = ++generation;
        auto self = shared_from_this();
        const std::string host =
            target.host.find(':') != std::string::npos ? "[" + target.host + "]" : target.host;
        request = {http::verb::post, target.target, 11};
        request.set(http::field::host, target.port == "80" ? host : host + ":" + target.port);
        request.set(http::field::user_agent, "gyrocald");
        request.set(http::field::content_type, "application/json");
        request.set(http::field::connection, "close");
        request.body() = *current;
        request.prepare_payload();
        buffer.clear();
        parser.emplace();
        parser->body_limit(64 * 1024);  // the answer is read and ignored: a bound, not a need
        deadline.expires_after(seconds(target.timeout_s));
        deadline.async_wait([self, gen](boost::system::error_code ec) {
            if (!ec && gen == self->generation) {
                self->fail(fmt::format("no answer within {:g} s", self->target.timeout_s));
            }
        });
        resolver.async_resolve(
            target.host, target.port,
            [self, gen](boost::system::error_code ec, const tcp::resolver::results_type& found) {
                if (gen != self->generation) {
                    return;
                }
                if (ec) {
                    return self->fail("cannot resolve " + self->target.host + ": " + ec.message());
                }
                asio::async_connect(
                    self->socket, found,
                    [self, gen](boost::system::error_code ec2, const tcp::endpoint&) {
                        if (gen != self->generation) {
                            return;
                        }
                        if (ec2) {
                            return self->fail("cannot connect: " + ec2.message());
                        }
                        self->write(gen);
                    });
            });
    }

    void write(std::uint64_t gen) {
        auto self = shared_from_this();
        http::async_write(socket, request, [self, gen](boost::system::error_code ec, std::size_t) {
            if (gen != self->generation) {
                return;
            }
            if (ec) {
                return self->fail("cannot send: " + ec.message());
            }
            http::async_read(self->socket, self->buffer, *self->parser,
                             [self, gen](boost::system::error_code ec2, std::size_t) {
                                 if (gen != self->generation) {
                                     return;
                                 }
                                 if (ec2) {
                                     return self->fail("no answer: " + ec2.message());
                                 }
                                 const unsigned status = self->parser->get().result_int();
                                 if (status < 200 || status > 299) {
                                     return self->fail("answered HTTP " + std::to_string(status));
                                 }
                                 self->succeed();
                             });
        });
    }

    void succeed() {
        end_attempt();
        ++delivered;
        current.reset();
        next();
    }

    void fail(const std::string& why) {
        end_attempt();
        if (attempt < kMaxRetries) {
            ++attempt;
            spdlog::warn("alerts: webhook {}: {}; retrying (attempt {} of {})", target.url, why,
                         attempt + 1, kMaxRetries + 1);
            auto self = shared_from_this();
            const std::uint64_t gen = generation;
            retry.expires_after(std::chrono::seconds(1 << (attempt - 1)));  // 1 s, then 2 s
            retry.async_wait([self, gen](boost::system::error_code ec) {
                if (!ec && gen == self->generation && !self->stopped) {
                    self->try_once();
                }
            });
            return;
        }
        spdlog::error("alerts: webhook {}: {}; alert dropped after {} attempts", target.url, why,
                      kMaxRetries + 1);
        ++failed;
        current.reset();
        next();
    }

    void stop() {
        if (stopped) {
            return;
        }
        stopped = true;
        end_attempt();
        retry.cancel();
        const std::size_t left = queue.size() + (current ? 1U : 0U);
        if (left > 0) {
            spdlog::warn("alerts: webhook {}: {} alerts undelivered at stop", target.url, left);
        }
        queue.clear();
        current.reset();
    }
};

WebhookSender::WebhookSender(asio::io_context& io, Webhook target)
    : impl_(std::make_shared<Impl>(io, std::move(target))) {}

WebhookSender::~WebhookSender() {
    impl_->stop();
}

void WebhookSender::send(std::string json) {
    impl_->push(std::move(json));
}

void WebhookSender::stop() {
    impl_->stop();
}

std::size_t WebhookSender::delivered() const {
    return impl_->delivered;
}

std::size_t WebhookSender::failed() const {
    return impl_->failed;
}

// ---- commands ----

struct CommandRunner::Impl : std::enable_shared_from_this<Impl> {
    explicit Impl(asio::io_context& io) : poll(io) {}

    struct Running {
        pid_t pid = 0;
        std::string program;
        std::string slot;  // the alert's kind and the command: one of each runs at a time
        std::chrono::steady_clock::time_point deadline;
        bool killed = false;
    };
    struct Pending {
        Command command;
        Alert alert;
    };
    static std::string slot_of(const Pending& p) {
        std::string key = p.alert.kind;
        for (const auto& arg : p.command.run) {
            key.append(1, '\0').append(arg);
        }
        return key;
    }
    std::size_t active() const {
        return static_cast<std::size_t>(std::count_if(running.begin(), running.end(),
                                                      [](const Running& r) { return !r.killed; }));
    }
    bool busy(const std::string& slot) const {
        return std::any_of(running.begin(), running.end(),
                           [&](const Running& r) { return !r.killed && r.slot == slot; });
    }
    asio::steady_timer poll;
    bool polling = false;
    bool stopped = false;
    std::vector<Running> running;
    std::deque<Pending> pending;
    std::size_t finished = 0;
    std::size_t killed = 0;
    DropLog drops;

    void push(const Command& c, const Alert& a) {
        if (stopped) {
            return;
        }
        if (pending.size() >= kMaxQueued) {
            pending.pop_front();
            drops.note("commands");
        }
        pending.push_back({c, a});
        start_more();
        schedule();
    }

    // The oldest pending run of each free slot, in queue order, while slots are left.
    void start_more() {
        for (auto it = pending.begin();
             !stopped && it != pending.end() && active() < kMaxRunning;) {
            if (busy(slot_of(*it))) {
                ++it;
                continue;
            }
            const Pending p = std::move(*it);
            it = pending.erase(it);
            spawn(p);
        }
    }

    void spawn(const Pending& p) {
        std::vector<std::string> env_text;
        for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
            if (std::strncmp(*e, "GYROCAL_ALERT_", 14) != 0) {
                env_text.emplace_back(*e);
            }
        }
        env_text.push_back("GYROCAL_ALERT_KIND=" + p.alert.kind);
        env_text.push_back("GYROCAL_ALERT_SESSION=" + p.alert.session);
        env_text.push_back("GYROCAL_ALERT_REASON=" + p.alert.reason);
        env_text.push_back("GYROCAL_ALERT_JSON=" + p.alert.json);
        std::vector<char*> envp;
        for (auto& s : env_text) {
            envp.push_back(s.data());
        }
        envp.push_back(nullptr);
        std::vector<std::string> args = p.command.run;
        std::vector<char*> argv;
        for (auto& s : args) {
            argv.push_back(s.data());
        }
        argv.push_back(nullptr);

        posix_spawn_file_actions_t fa;
        posix_spawnattr_t attr;
        posix_spawn_file_actions_init(&fa);
        posix_spawnattr_init(&attr);
        posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
        // Only 0, 1 and 2: the daemon's sockets and journal stay its own.
        posix_spawn_file_actions_addclosefrom_np(&fa, 3);
        sigset_t none;
        sigemptyset(&none);
        sigset_t defaults;
        sigemptyset(&defaults);
        for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGCHLD, SIGUSR1, SIGUSR2}) {
            sigaddset(&defaults, sig);
        }
        posix_spawnattr_setsigmask(&attr, &none);
        posix_spawnattr_setsigdefault(&attr, &defaults);
        posix_spawnattr_setpgroup(&attr, 0);  // its own group: the timeout kills its children too
        posix_spawnattr_setflags(
            &attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
        pid_t pid = 0;
        const int rc = posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), envp.data());
        posix_spawn_file_actions_destroy(&fa);
        posix_spawnattr_destroy(&attr);
        if (rc != 0) {
            spdlog::error("alerts: command {}: cannot run it: {}", p.command.run[0],
                          std::strerror(rc));
            ++finished;
            return;
        }
        running.push_back({pid, p.command.run[0], slot_of(p),
                           std::chrono::steady_clock::now() + seconds(p.command.timeout_s), false});
    }

    void schedule() {
        if (polling || running.empty() || stopped) {
            return;
        }
        polling = true;
        poll.expires_after(std::chrono::milliseconds(50));
        poll.async_wait([self = shared_from_this()](boost::system::error_code ec) {
            self->polling = false;
            if (ec || self->stopped) {
                return;
            }
            self->reap();
            self->start_more();
            self->schedule();
        });
    }

    void reap() {
        const auto now = std::chrono::steady_clock::now();
        for (auto it = running.begin(); it != running.end();) {
            int status = 0;
            const pid_t r = ::waitpid(it->pid, &status, WNOHANG);
            if (r == it->pid || (r < 0 && errno == ECHILD)) {
                if (r == it->pid && !it->killed &&
                    !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
                    spdlog::warn("alerts: command {} ended with {} {}", it->program,
                                 WIFEXITED(status) ? "status" : "signal",
                                 WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
                }
                ++finished;
                it = running.erase(it);
                continue;
            }
            if (!it->killed && now >= it->deadline) {
                spdlog::warn("alerts: command {} (pid {}) still runs at its timeout: killed",
                             it->program, it->pid);
                ::kill(-it->pid, SIGKILL);
                it->killed = true;
                ++killed;
            }
            ++it;
        }
    }

    void stop() {
        if (stopped) {
            return;
        }
        stopped = true;
        poll.cancel();
        for (const auto& r : running) {
            ::kill(-r.pid, SIGKILL);
            int status = 0;
            ::waitpid(r.pid, &status, 0);  // SIGKILL: it ends at once
            ++finished;
        }
        running.clear();
        if (!pending.empty()) {
            spdlog::warn("alerts: {} commands not run at stop", pending.size());
        }
        pending.clear();
    }
};

CommandRunner::CommandRunner(asio::io_context& io) : impl_(std::make_shared<Impl>(io)) {}

CommandRunner::~CommandRunner() {
    impl_->stop();
}

void CommandRunner::run(const Command& command, const Alert& alert) {
    impl_->push(command, alert);
}

void CommandRunner::stop() {
    impl_->stop();
}

std::size_t CommandRunner::finished() const {
    return impl_->finished;
}

std::size_t CommandRunner::killed() const {
    return impl_->killed;
}

std::size_t CommandRunner::running() const {
    return impl_->active();
}

}  // namespace gyrocal::alerts
