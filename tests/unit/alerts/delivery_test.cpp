// Delivery of alerts (docs/console.md "Alerts"): commands run without a shell with the alert in
// their environment, killed at their timeout, at most four at a time; webhooks POSTed to a receiver
// on 127.0.0.1, retried at most twice.
#include "gyrocal/alerts/delivery.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "gyrocal/alerts/alerts.hpp"

namespace gyrocal::alerts {
namespace {

namespace asio = boost::asio;
namespace http = boost::beast::http;
using tcp = asio::ip::tcp;
using ::testing::HasSubstr;

// Runs the loop until `done` or `limit` of real time (a bounded wait).
template <class Pred>
bool run_until(asio::io_context& io, Pred done, std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (!done() && std::chrono::steady_clock::now() < end) {
        io.restart();
        io.run_for(std::chrono::milliseconds(10));
    }
    return done();
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

class TempDir {
  public:
    TempDir() {
        char tmpl[] = "/tmp/gyrocal-alerts-XXXXXX";
        path_ = ::mkdtemp(tmpl);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path script(const std::string& name, const std::string& body) const {
        const auto p = path_ / name;
        std::ofstream(p) << "#!/bin/sh\n" << body;
        ::chmod(p.c_str(), 0755);
        return p;
    }

  private:
    std::filesystem::path path_;
};

TEST(CommandRunner, RunsWithTheAlertInItsEnvironmentAndStdinEmpty) {
    TempDir dir;
    const auto out = dir.path() / "env.txt";
    // The script writes its environment and what it read on stdin: /dev/null gives nothing.
    const auto script =
        dir.script("dump.sh", "env > \"$1\"\nprintf 'stdin=[%s]\\n' \"$(cat)\" >> \"$1\"\n");
    asio::io_context io;
    CommandRunner runner(io);
    runner.run(
        Command{{script.string(), out.string()}, 5.0},
        {"suspended", "s-1", "link: gyro: link lost; it's $HOME `x`", R"({"kind":"suspended"})"});
    ASSERT_TRUE(run_until(
        io, [&] { return runner.finished() == 1; }, std::chrono::seconds(10)));
    const std::string env = slurp(out);
    EXPECT_THAT(env, HasSubstr("GYROCAL_ALERT_KIND=suspended\n"));
    EXPECT_THAT(env, HasSubstr("GYROCAL_ALERT_SESSION=s-1\n"));
    // No shell between: the reason arrives as written, $HOME and backquotes unexpanded.
    EXPECT_THAT(env, HasSubstr("GYROCAL_ALERT_REASON=link: gyro: link lost; it's $HOME `x`\n"));
    EXPECT_THAT(env, HasSubstr("GYROCAL_ALERT_JSON={\"kind\":\"suspended\"}\n"));
    EXPECT_THAT(env, HasSubstr("stdin=[]\n"));
    EXPECT_EQ(runner.killed(), 0U);
}

TEST(CommandRunner, KillsACommandAtItsTimeout) {
    TempDir dir;
    const auto script = dir.script("sleep.sh", "sleep 30\n");
    asio::io_context io;
    CommandRunner runner(io);
    const auto t0 = std::chrono::steady_clock::now();
    runner.run(Command{{script.string()}, 0.3}, {"stall", "s", "r", "{}"});
    ASSERT_TRUE(run_until(
        io, [&] { return runner.finished() == 1; }, std::chrono::seconds(10)));
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(runner.killed(), 1U);
    // 0.3 s, plus one 50 ms poll to see it, plus a poll to reap it; far below the 30 s sleep.
    EXPECT_GE(took, 0.3);
    EXPECT_LT(took, 2.0);
}

TEST(CommandRunner, RunsOneAtATimePerKindAndCommandAndAtMostEightInAll) {
    TempDir dir;
    const auto script = dir.script("nap.sh", "sleep 0.3\n");
    asio::io_context io;
    CommandRunner runner(io);
    // Six alerts of one kind for one command: one after the other.
    for (int i = 0; i < 6; ++i) {
        runner.run(Command{{script.string()}, 5.0}, {"fault", "s", "r", "{}"});
    }
    EXPECT_EQ(runner.running(), 1U);
    // Ten commands (another argument each) for one kind: eight at once, the cap.
    for (int i = 0; i < 10; ++i) {
        runner.run(Command{{script.string(), std::to_string(i)}, 5.0}, {"stall", "s", "r", "{}"});
    }
    EXPECT_EQ(runner.running(), kMaxRunning);
    std::size_t most = 0;
    ASSERT_TRUE(run_until(
        io,
        [&] {
            most = std::max(most, runner.running());
            return runner.finished() == 16;
        },
        std::chrono::seconds(20)));
    EXPECT_EQ(most, kMaxRunning);
}

// Issue 30 item 8: four `resumed` commands that never exit hold one slot between them, and the
// pager for `broken` runs at once, well within its own timeout.
TEST(CommandRunner, FourHungCommandsDoNotDelayABrokenAlert) {
    TempDir dir;
    const auto hung = dir.script("hung.sh", "sleep 30\n");
    const auto out = dir.path() / "paged.txt";
    const auto pager = dir.script("pager.sh", "echo \"$GYROCAL_ALERT_KIND\" > \"$1\"\n");
    asio::io_context io;
    CommandRunner runner(io);
    for (int i = 0; i < 4; ++i) {
        runner.run(Command{{hung.string()}, 1.2}, {"resumed", "s", "link back", "{}"});
    }
    const auto t0 = std::chrono::steady_clock::now();
    runner.run(Command{{pager.string(), out.string()}, 1.0}, {"broken", "s", "disk full", "{}"});
    ASSERT_TRUE(run_until(
        io, [&] { return std::filesystem::exists(out) && slurp(out) == "broken\n"; },
        std::chrono::seconds(10)));
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(took, 1.0);  // its own timeout; the hung ones' is 1.2 s each
    // The hung ones are killed at their timeout, one after the other, each freeing its slot.
    ASSERT_TRUE(run_until(
        io, [&] { return runner.finished() == 5; }, std::chrono::seconds(20)));
    EXPECT_EQ(runner.killed(), 4U);
}

TEST(CommandRunner, AProgramThatCannotRunIsALogLine) {
    asio::io_context io;
    CommandRunner runner(io);
    runner.run(Command{{"/nonexistent/page-oncall"}, 5.0}, {"fault", "s", "r", "{}"});
    EXPECT_EQ(runner.finished(), 1U);
    EXPECT_EQ(runner.running(), 0U);
}

// A receiver on 127.0.0.1, port 0, on its own thread: answers each POST with the next status
// of `statuses` (then 200), one request per connection, and keeps what it got.
class Receiver {
  public:
    explicit Receiver(std::vector<unsigned> statuses = {})
        : acceptor_(io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)),
          statuses_(std::move(statuses)) {
        thread_ = std::thread([this] { serve(); });
    }
    ~Receiver() {
        boost::system::error_code ignored;
        stop_ = true;
        // Wake the blocking accept with a connection of our own.
        tcp::socket s(io_);
        s.connect(acceptor_.local_endpoint(), ignored);
        thread_.join();
    }
    std::string url() const {
        return "http://127.0.0.1:" + std::to_string(acceptor_.local_endpoint().port()) + "/hook";
    }
    std::vector<http::request<http::string_body>> got() {
        const std::lock_guard lock(mutex_);
        return got_;
    }

  private:
    void serve() {
        while (!stop_) {
            boost::system::error_code ec;
            tcp::socket s(io_);
            acceptor_.accept(s, ec);
            if (ec || stop_) {
                return;
            }
            boost::beast::flat_buffer buf;
            http::request<http::string_body> req;
            http::read(s, buf, req, ec);
            if (ec) {
                continue;
            }
            unsigned status = 200;
            {
                const std::lock_guard lock(mutex_);
                got_.push_back(req);
                if (answered_ < statuses_.size()) {
                    status = statuses_[answered_];
                }
                ++answered_;
            }
            http::response<http::string_body> res{static_cast<http::status>(status), 11};
            res.body() = "ok";
            res.prepare_payload();
            http::write(s, res, ec);
        }
    }

    asio::io_context io_;
    tcp::acceptor acceptor_;
    std::vector<unsigned> statuses_;
    std::size_t answered_ = 0;
    std::mutex mutex_;
    std::vector<http::request<http::string_body>> got_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

Webhook hook(const std::string& url, double timeout_s = 2.0) {
    Webhook w;
    std::string why;
    EXPECT_TRUE(split_url(url, w, why)) << why;
    w.timeout_s = timeout_s;
    return w;
}

TEST(WebhookSender, PostsEachAlertInOrderAsJson) {
    Receiver rx;
    asio::io_context io;
    WebhookSender sender(io, hook(rx.url()));
    for (int i = 1; i <= 3; ++i) {
        sender.send(R"({"n":)" + std::to_string(i) + "}");
    }
    ASSERT_TRUE(run_until(
        io, [&] { return sender.delivered() == 3; }, std::chrono::seconds(10)));
    const auto got = rx.got();
    ASSERT_EQ(got.size(), 3U);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(got[i].method(), http::verb::post);
        EXPECT_EQ(got[i].target(), "/hook");
        EXPECT_EQ(got[i][http::field::content_type], "application/json");
        EXPECT_EQ(got[i].body(), R"({"n":)" + std::to_string(i + 1) + "}");
    }
    EXPECT_EQ(sender.failed(), 0U);
}

TEST(WebhookSender, RetriesTwiceThenSucceedsOrGivesUp) {
    // 500, 503 then 200: delivered at the third attempt, after 1 s and 2 s of back-off.
    {
        Receiver rx({500, 503});
        asio::io_context io;
        WebhookSender sender(io, hook(rx.url()));
        sender.send("{}");
        ASSERT_TRUE(run_until(
            io, [&] { return sender.delivered() == 1; }, std::chrono::seconds(10)));
        EXPECT_EQ(rx.got().size(), 3U);
    }
    // Three failures: given up, nothing more is tried.
    {
        Receiver rx({500, 500, 500});
        asio::io_context io;
        WebhookSender sender(io, hook(rx.url()));
        sender.send("{}");
        ASSERT_TRUE(run_until(
            io, [&] { return sender.failed() == 1; }, std::chrono::seconds(10)));
        run_until(
            io, [] { return false; }, std::chrono::milliseconds(300));
        EXPECT_EQ(rx.got().size(), 3U);
        EXPECT_EQ(sender.delivered(), 0U);
    }
}

TEST(WebhookSender, ASilentReceiverTimesOut) {
    // A listener that never accepts: the connection completes in the kernel's backlog, the
    // request is sent, no answer comes; each attempt ends at its 0.2 s timeout.
    asio::io_context io;
    tcp::acceptor mute(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
    WebhookSender sender(
        io, hook("http://127.0.0.1:" + std::to_string(mute.local_endpoint().port()) + "/", 0.2));
    const auto t0 = std::chrono::steady_clock::now();
    sender.send("{}");
    ASSERT_TRUE(run_until(
        io, [&] { return sender.failed() == 1; }, std::chrono::seconds(10)));
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // 3 attempts of 0.2 s and back-offs of 1 s and 2 s: 3.6 s.
    EXPECT_GE(took, 3.5);
    EXPECT_LT(took, 5.0);
}

// The event side, in virtual time: which events alert, the prompt and stall alerts, the
// summary.
class AlertsTest : public ::testing::Test {
  protected:
    std::chrono::steady_clock::time_point now_{std::chrono::seconds(5000)};
    asio::io_context io_;
    std::unique_ptr<Alerts> make(AlertsConfig c = {}) {
        if (c.commands.empty() && c.webhooks.empty()) {
            c.commands.push_back(Command{{"/bin/true"}, 5.0});
        }
        return std::make_unique<Alerts>(io_, c, [this] { return now_; });
    }
    static std::vector<std::string> kinds(const Alerts& a) {
        std::vector<std::string> k;
        for (const auto& j : a.sent()) {
            k.push_back(j["kind"].get<std::string>());
        }
        return k;
    }
};

TEST_F(AlertsTest, JournalEventsBecomeAlerts) {
    auto a = make();
    a->on_event("s1", "state", {{"state", "running"}, {"reason", ""}});
    a->on_event("s1", "suspend",
                {{"reason", "link: gyro lost"}, {"station_time_s", 12.5}, {"seq", 7}});
    a->on_event("s1", "resume", {{"reason", "conditions held"}, {"station_time_s", 80.0}});
    a->on_event("s1", "step", {{"reason", "x"}});
    a->on_event("s1", "reading", {{"index", 1}});
    a->on_event("s1", "fault", {{"reason", "drive fault"}, {"station_time_s", 90.0}});
    a->on_event("s1", "finish", {{"reason", "done"}, {"station_time_s", 99.0}});
    a->on_event("s1", "broken", {{"reason", "bad"}});
    EXPECT_EQ(kinds(*a),
              (std::vector<std::string>{"suspended", "resumed", "fault", "finished", "broken"}));
    const auto& first = a->sent()[0];
    EXPECT_EQ(first["session"], "s1");
    EXPECT_EQ(first["reason"], "link: gyro lost");
    EXPECT_EQ(first["station_time_s"], 12.5);
    EXPECT_EQ(first["seq"], 7);
    const std::string at = first["at"];
    EXPECT_EQ(at.size(), 24U);  // 2026-01-05T10:00:00.123Z
    EXPECT_EQ(at.back(), 'Z');
    a->stop();
}

TEST_F(AlertsTest, OnlyTheKindsListed) {
    AlertsConfig c;
    c.on = {"fault"};
    auto a = make(c);
    a->on_event("s", "suspend", {{"reason", "r"}});
    a->on_event("s", "fault", {{"reason", "r"}});
    EXPECT_EQ(kinds(*a), (std::vector<std::string>{"fault"}));
}

TEST_F(AlertsTest, APromptWaitingAlertsOnceAfterPromptAfterMin) {
    AlertsConfig c;
    c.prompt_after_min = 10;
    c.stall_after_min = 10080;  // a week: no stall alert in this test
    auto a = make(c);
    a->on_event("s", "state", {{"state", "running"}});
    a->on_event("s", "prompt", {{"reason", "p1: turn"}, {"seq", 3}});  // the journal's
    a->on_event("s", "prompt", {{"prompt_id", "p1"}, {"text", "turn the mount"}});
    now_ += std::chrono::seconds(599);
    a->tick(now_);
    EXPECT_TRUE(a->sent().empty()) << "9 min 59 s: not yet";
    now_ += std::chrono::seconds(1);
    a->tick(now_);
    a->tick(now_ + std::chrono::seconds(60));
    ASSERT_EQ(kinds(*a), (std::vector<std::string>{"prompt"}));
    EXPECT_EQ(a->sent()[0]["prompt_id"], "p1");
    EXPECT_EQ(a->sent()[0]["waiting_s"], 600.0);
    EXPECT_THAT(a->sent()[0]["reason"].get<std::string>(), HasSubstr("turn the mount"));
    // A prompt confirmed in time never alerts.
    a->on_event("t", "state", {{"state", "running"}});
    a->on_event("t", "prompt", {{"prompt_id", "p1"}, {"text", "x"}});
    a->on_event("t", "confirm", {{"reason", "p1: x"}});
    a->tick(now_ + std::chrono::seconds(3600));
    EXPECT_EQ(a->sent().size(), 1U);
}

TEST_F(AlertsTest, AStallIsNoReadingForStallAfterMinWhileRunning) {
    AlertsConfig c;
    c.stall_after_min = 15;
    auto a = make(c);
    a->on_event("s", "state", {{"state", "running"}});
    now_ += std::chrono::minutes(10);
    a->on_event("s", "reading", {{"index", 0}});
    now_ += std::chrono::seconds(899);
    a->tick(now_);
    EXPECT_TRUE(a->sent().empty()) << "14 min 59 s after the reading";
    now_ += std::chrono::seconds(1);
    a->tick(now_);
    a->tick(now_ + std::chrono::minutes(30));  // once per silence
    ASSERT_EQ(kinds(*a), (std::vector<std::string>{"stall"}));
    EXPECT_EQ(a->sent()[0]["silent_s"], 900.0);
    // A suspended session is not stalled, however long it waits.
    a->on_event("u", "state", {{"state", "suspended"}});
    a->tick(now_ + std::chrono::hours(5));
    EXPECT_EQ(a->sent().size(), 1U);
}

TEST_F(AlertsTest, AFlappingLinkGivesFiveAndASummary) {
    auto a = make();
    // 1000 alerts in 60 s (every 60 ms): 5 sent, 995 held; at 60 s one summary of 995.
    for (int i = 0; i < 1000; ++i) {
        a->on_event("s", i % 2 == 0 ? "suspend" : "resume", {{"reason", "link"}});
        now_ += std::chrono::milliseconds(60);
        a->tick(now_);
    }
    // The last event came at 59.94 s; the tick after it ran at 60 s, when the first left.
    ASSERT_EQ(a->sent().size(), 6U);
    const auto& s = a->sent()[5];
    EXPECT_EQ(s["kind"], "summary");
    EXPECT_EQ(s["session"], "s");
    // Held: i = 5..999; even ones (suspend) 6..998 = 497, odd (resume) 5..999 = 498.
    EXPECT_EQ(s["held_back"], (Json{{"resumed", 498}, {"suspended", 497}}));
    EXPECT_EQ(s["window_s"], 60.0);
}

}  // namespace
}  // namespace gyrocal::alerts
