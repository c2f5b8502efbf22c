#pragma once
// The daemon's control side, on one Boost.Asio event loop: the Unix socket of the control API
// (daemon/protocol), the stations and the sessions (session::Session, one thread each), the
// event stream to subscribers, and the watchdog.
//
// One session per station at a time. Every request gets one reply; a bad one gets an error
// reply and the connection stays open. A subscriber whose unsent events pass the queue limit
// is dropped, never waited for.

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/steady_timer.hpp>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/control/request.hpp"
#include "gyrocal/daemon/config.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/session/session.hpp"

namespace gyrocal::daemon {

struct StationInfo {
    std::string name;  // the file's stem
    std::filesystem::path file;
    bool online = false;
    std::string reason;  // why not online
};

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

  private:
    struct Client;
    void accept();
    void read(const std::shared_ptr<Client>& c);
    void send(const std::shared_ptr<Client>& c, std::string line, bool event = false);
    void write(const std::shared_ptr<Client>& c);
    void drop(const std::shared_ptr<Client>& c, const std::string& why);
    std::string handle(const std::shared_ptr<Client>& c, std::string_view line);
    std::string dispatch(const std::shared_ptr<Client>& c, const control::Request& request);
    std::string start(const control::Json& id, const control::StartRequest& r);
    std::string status(const control::Json& id, const control::StatusRequest& r);
    std::string list(const control::Json& id);
    std::string show(const control::Json& id, const std::string& session);
    std::string results(const control::Json& id, const std::string& session);
    std::string certificate(const control::Json& id, const std::string& session);
    // The live session `id`, or an error reply in `reply`.
    session::Session* live(const control::Json& id, const std::string& session,
                           const std::optional<std::string>& by, std::string& reply);
    void on_event(const std::string& session, const std::string& kind, const session::Json& fields);
    void broadcast(const std::string& session, const std::string& line);
    void tick();
    const StationInfo* station(const std::string& name) const;
    std::unique_ptr<session::Session> make_session(journal::SessionRecord record,
                                                   const StationInfo& st, bool resumed,
                                                   std::optional<engine::Plan> plan,
                                                   std::string& why);

    boost::asio::io_context& io_;
    DaemonConfig config_;
    journal::Journal journal_;
    drivers::PluginRegistry& registry_;
    std::unique_ptr<boost::asio::local::stream_protocol::acceptor> acceptor_;
    boost::asio::steady_timer timer_;
    std::set<std::shared_ptr<Client>> clients_;
    std::vector<StationInfo> stations_;
    std::map<std::string, std::unique_ptr<session::Session>> sessions_;  // live, by id
    std::optional<std::chrono::microseconds> watchdog_;
    std::chrono::steady_clock::time_point last_ping_{};
    bool stopping_ = false;
};

}  // namespace gyrocal::daemon
