#pragma once
// The daemon's control side, on one Boost.Asio event loop: the Unix socket of the control API
// (daemon/protocol), the stations and the sessions (session::Session, one thread each), the
// event stream to subscribers, and the watchdog.
//
// Its parts, a file each (issue 29): server.cpp the life of the daemon (construction, ready,
// the tick, stop) and the dispatch of requests; transport.cpp the socket's clients and their
// line framing; event_fanout.cpp the events to the alerts, the socket subscribers and the HTTP
// streams; start_verb.cpp the start verb around the start policy (start_policy.hpp, a pure
// function); issue.cpp the issue verb; read_verbs.cpp and control_verbs.cpp the verbs that
// answer at once; station_probe.cpp, session_registry.cpp and watchdog.cpp their classes.
//
// One session per station at a time. Every request gets one reply; a bad one gets an error
// reply and the connection stays open. A subscriber whose unsent events pass the queue limit
// is dropped, never waited for.

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/control/request.hpp"
#include "gyrocal/daemon/config.hpp"
#include "gyrocal/daemon/session_registry.hpp"
#include "gyrocal/daemon/station_probe.hpp"
#include "gyrocal/daemon/watchdog.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/preflight/checks.hpp"
#include "gyrocal/preflight/history.hpp"
#include "gyrocal/session/session.hpp"
#include "gyrocal/station/station.hpp"
#include "gyrocal/tokens/token_store.hpp"

namespace gyrocal::alerts {
class Alerts;
}

namespace gyrocal::daemon {

class Server {
  public:
    Server(boost::asio::io_context& io, DaemonConfig config, journal::Journal journal,
           drivers::PluginRegistry& registry);
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;

    // Finds the station files and connects each station's drivers once (READY means they
    // answered), then disconnects them: a session connects its own.
    void probe_stations();
    // Resumes every unfinished session the journal holds, or marks it broken with the reason.
    void resume_unfinished();
    // Binds the socket (mode 0660); an error names the path.
    Result<void> listen();
    // Tells systemd the daemon is ready (after probe_stations, resume_unfinished and listen),
    // and starts the watchdog pings and the reaping of ended sessions.
    void ready();
    // SIGTERM: stops accepting, checkpoints every session, joins their threads.
    void stop();

    const std::vector<StationInfo>& stations() const { return stations_; }
    // The web console's tokens (docs/console.md "Tokens"), loaded from config.tokens_file at
    // construction (an InputError there is the constructor's). On the event loop only.
    tokens::TokenStore& tokens() { return tokens_; }

    // The HTTP front (daemon/http, docs/console.md "The web console") uses the same verbs as the
    // socket.
    using ReplyFn = std::function<void(std::string)>;
    // One control-API request line; its reply line to `done`, at once or later (start, issue).
    void request(std::string_view line, const ReplyFn& done);
    // Every event of `session` (or of all) to `sink` until it returns false or unsubscribe();
    // 0, with the error reply in `error`, for an unknown session.
    using EventSink = std::function<bool(std::string_view kind, std::string_view line)>;
    std::size_t subscribe(const std::optional<std::string>& session, EventSink sink,
                          std::string& error);
    void unsubscribe(std::size_t id);
    // The Prometheus page (docs/console.md "Metrics"): the live sessions' status, the journal's
    // sessions and stations, and the commit latency.
    std::string metrics();

  private:
    struct Client;
    // ---- transport.cpp: the socket's clients ----
    void accept();
    void read(const std::shared_ptr<Client>& c);
    void process(const std::shared_ptr<Client>& c);
    void finish_if_done(const std::shared_ptr<Client>& c);
    void sweep_clients();
    void send(const std::shared_ptr<Client>& c, std::string line, bool event = false);
    void write(const std::shared_ptr<Client>& c);
    void drop(const std::shared_ptr<Client>& c, const std::string& why);
    void drop_all_clients();
    // ---- server.cpp: requests ----
    // The reply, or nothing when it comes later (start: compiled off the loop).
    std::optional<std::string> handle(const std::shared_ptr<Client>& c, std::string_view line);
    // `c` is null for a request from the HTTP front, which has no socket to subscribe.
    std::string dispatch(Client* c, const control::Request& request);
    // ---- start_verb.cpp: start, checked on the loop, compiled off it, committed on it ----
    struct PreparedStart;
    // The reply now, or nothing when it comes later to `done` (compiled off the loop).
    std::optional<std::string> start(const control::Json& id, const control::StartRequest& r,
                                     ReplyFn done);
    void prepare_start(PreparedStart& job, const control::Json& id, const control::StartRequest& r,
                       const std::string& station_name, const std::filesystem::path& station_file,
                       const std::filesystem::path& file);
    std::string commit_start(const control::Json& id, const control::StartRequest& r,
                             const std::filesystem::path& file, PreparedStart& job);
    // ---- issue.cpp: the reply comes later, the documents are drawn on the compile worker ----
    std::optional<std::string> issue(const control::Json& id, const control::IssueRequest& r,
                                     ReplyFn done);
    // ---- reanalyse_verb.cpp: the same, for a session's results and draft (issue 30 item 4) ----
    std::optional<std::string> reanalyse(const control::Json& id,
                                         const control::ReanalyseRequest& r, ReplyFn done);
    // ---- preflight_verb.cpp: the checks before a night, and the environment history ----
    std::optional<std::string> preflight(const control::Json& id,
                                         const control::PreflightRequest& r, ReplyFn done);
    // On the compile worker: the checks of `plan` on `parsed`, with the history given.
    preflight::Report run_checks(const station::Station& parsed, const std::string& station,
                                 const engine::Plan& plan,
                                 const std::vector<preflight::EnvironmentSample>& history);
    // From tick(): a sample of each station's sensor every environment_sample_s.
    void sample_environment();
    preflight::EnvironmentHistory& history(const std::string& station);
    std::filesystem::path history_file(const std::string& station) const;
    // ---- event_fanout.cpp ----
    // A socket client's `subscribe`: its events from now on (of one session, or all).
    std::string subscribe_client(Client& c, const control::Json& id,
                                 const control::SubscribeRequest& r);
    void on_event(const std::string& session, const std::string& kind, const session::Json& fields);
    // An event to the alerts and every subscriber, on the loop, from any thread.
    void post_event(const std::string& session, const std::string& kind,
                    const session::Json& fields);
    void broadcast(const std::string& session, const std::string& kind, const std::string& line);
    // ---- server.cpp: the loop's tick, the stations and the sessions ----
    void tick();
    void check_journal();
    const StationInfo* station(const std::string& name) const;
    std::unique_ptr<session::Session> make_session(journal::SessionRecord record,
                                                   const StationInfo& st, bool resumed,
                                                   std::optional<engine::Plan> plan,
                                                   std::string& why);

    boost::asio::io_context& io_;
    DaemonConfig config_;
    tokens::TokenStore tokens_;  // after config_, which names its file
    journal::Journal journal_;
    drivers::PluginRegistry& registry_;
    std::unique_ptr<boost::asio::local::stream_protocol::acceptor> acceptor_;
    boost::asio::steady_timer timer_;
    boost::asio::steady_timer accept_timer_;    // the back-off after a failed accept
    boost::asio::thread_pool compile_pool_{1};  // start's station check and compile
    std::chrono::milliseconds accept_backoff_{0};
    std::chrono::steady_clock::time_point last_accept_error_log_{};
    std::size_t max_clients_ = 64;
    bool issuing_ = false;      // one certificate is issued at a time: each takes the next number
    bool reanalysing_ = false;  // one reanalyse at a time, on the one compile worker
    std::size_t refused_ = 0;   // connections refused since the last log line about it
    std::chrono::steady_clock::time_point last_refusal_log_{};
    std::size_t total_queued_ = 0;  // unread reply bytes of every client
    std::set<std::shared_ptr<Client>> clients_;
    struct Listener {
        std::optional<std::string> filter;  // one session's events, or all
        EventSink sink;
    };
    std::map<std::size_t, Listener> listeners_;  // the HTTP event streams, by subscription id
    std::size_t next_listener_ = 1;
    std::vector<StationInfo> stations_;
    SessionRegistry sessions_;
    std::string journal_problem_;  // why the journal's file cannot be written, if it cannot
    std::chrono::steady_clock::time_point last_journal_check_{};
    Watchdog watchdog_;
    bool stopping_ = false;
    double started_unix_s_ = 0.0;  // for the metrics' start time
    std::unique_ptr<alerts::Alerts> alerts_;
    // The stations' environment histories (preflight_verb.cpp), loaded on first use.
    std::map<std::string, std::unique_ptr<preflight::EnvironmentHistory>> histories_;
    std::chrono::steady_clock::time_point last_environment_sample_{};
    std::size_t sampling_ = 0;  // sensor reads posted to the compile worker, not yet back  // when
                                // `alerts:` is set (docs/console.md "Alerts")
};

}  // namespace gyrocal::daemon
