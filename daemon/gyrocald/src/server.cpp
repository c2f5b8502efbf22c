#include "gyrocal/daemon/server.hpp"

#include <grp.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/asio/write.hpp>
#include <deque>
#include <random>
#include <sstream>

#include "gyrocal/alerts/alerts.hpp"
#include "gyrocal/api/base64.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/control/banner.hpp"
#include "gyrocal/control/line_assembler.hpp"
#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/daemon/sd_notify.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/engine/estimate.hpp"
#include "gyrocal/metrics/metrics.hpp"
#include "gyrocal/session/device_stats.hpp"
#include "gyrocal/session/outputs.hpp"
#include "gyrocal/session/record_outputs.hpp"
#include "gyrocal/station/station.hpp"
#include "issue.hpp"
#include "token_verbs.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using local = asio::local::stream_protocol;
using control::ErrorCode;
using control::Json;

// Replies a client may have queued before the daemon stops reading its further requests until
// it reads (back-pressure, as TCP's window does); the hard caps are ClientLimits'.
inline constexpr std::size_t kReadPauseBytes = 1U << 20U;

struct Server::Client {
    explicit Client(local::socket s) : socket(std::move(s)) {}
    local::socket socket;
    control::LineAssembler lines;
    std::array<char, 4096> buffer{};
    struct Line {
        std::string text;
        bool event = false;
    };
    std::deque<Line> out;
    std::deque<control::Frame> pending;  // lines received, not yet handled (back-pressure)
    std::size_t queued = 0;              // bytes in `out`
    std::size_t queued_events = 0;       // of which events (the subscriber limit counts these)
    bool eof = false;      // the client has sent all it will; close once everything is answered
    bool reading = false;  // a read is armed
    bool paused = false;   // not read until it reads its replies
    bool busy = false;     // a reply is being prepared off the loop (start); the rest waits
    bool writing = false;
    bool subscribed = false;
    std::optional<std::string> filter;  // one session's events, or all
    bool closed = false;
    std::chrono::steady_clock::time_point last_active = std::chrono::steady_clock::now();
    std::chrono::steady_clock::time_point line_started{};  // first byte of an unfinished line
    std::string peer;  // "uid 1000 (pid 4242)", from SO_PEERCRED, for the log
};

namespace {

std::string new_session_id(const std::string& station) {
    const std::string now = journal::utc_now();  // 2024-05-01T12:34:56.789Z
    std::string stamp;
    for (const char ch : now.substr(0, 19)) {
        if (ch != '-' && ch != ':') {
            stamp += ch;
        }
    }
    std::random_device rd;
    char tail[8];
    std::snprintf(tail, sizeof tail, "%04x", rd() & 0xFFFFU);
    return station + "-" + stamp + "-" + tail;
}

// Who is at the other end of a Unix socket, for the log (the kernel's word, not the client's).
std::string peer_of(local::socket& socket) {
    struct ucred cred {};
    socklen_t len = sizeof cred;
    if (::getsockopt(socket.native_handle(), SOL_SOCKET, SO_PEERCRED, &cred, &len) != 0) {
        return "(unknown peer)";
    }
    return "uid " + std::to_string(cred.uid) + " (pid " + std::to_string(cred.pid) + ")";
}

std::string format_seconds(double s) {
    std::ostringstream out;
    out << s << " s";
    return out.str();
}

// Ops that need somebody at the station: a prompt, or a pointing change the table cannot make.
std::optional<std::string> needs_operator(const engine::Plan& plan) {
    for (const auto& op : plan.ops) {
        const auto* compensation = std::get_if<engine::EarthRateCompensation>(&op.kind);
        if (std::holds_alternative<engine::Prompt>(op.kind) ||
            (compensation != nullptr && compensation->operator_set) ||
            (std::holds_alternative<engine::SetPointing>(op.kind) &&
             !std::get<engine::SetPointing>(op.kind).motorised)) {
            return op.where.describe() + ": " + engine::describe(op);
        }
    }
    return std::nullopt;
}

// The verify verb: the session's hash chain in the journal recomputed. The reply's own "ok" is
// the request's; the chain's verdict is "intact", with the first bad row when it is not.
std::string verify_chain(const journal::Journal& journal, const Json& id,
                         const std::string& session) {
    auto report = journal.verify(session);
    if (!report) {
        return control::encode_error(
            id,
            report.error().code == Errc::invalid_state ? ErrorCode::not_found : ErrorCode::internal,
            report.error().describe());
    }
    const auto& r = report.value();
    Json body{{"session", session},
              {"intact", r.ok()},
              {"rows", r.rows},
              {"discarded", r.discarded},
              {"message", r.describe()}};
    if (r.first_bad) {
        const auto& b = *r.first_bad;
        body["first_bad"] = {
            {"table", b.table},
            {"rowid", b.rowid},
            {"key", b.key},
            {"chain_seq", b.chain_seq ? Json(*b.chain_seq) : Json(nullptr)},
            {"problem", std::string{journal::to_string(b.problem)}},
            {"missing_seq", b.missing_seq != 0 ? Json(b.missing_seq) : Json(nullptr)},
            {"detail", b.detail}};
    }
    return control::encode_ok(id, body);
}

}  // namespace

Server::Server(asio::io_context& io, DaemonConfig config, journal::Journal journal,
               drivers::PluginRegistry& registry)
    : io_(io),
      config_(std::move(config)),
      tokens_(tokens::TokenStore::load(config_.tokens_file)),
      journal_(std::move(journal)),
      registry_(registry),
      timer_(io),
      accept_timer_(io),
      watchdog_(watchdog_interval()) {
    // Half the descriptors the process may open, at most, go to clients: the journal's
    // connections (three files each), the device links, the plugins and the log need the rest.
    struct rlimit nofile {};
    std::size_t fd_share = config_.clients.max_connections;
    if (::getrlimit(RLIMIT_NOFILE, &nofile) == 0 && nofile.rlim_cur != RLIM_INFINITY) {
        fd_share = std::max<std::size_t>(4, static_cast<std::size_t>(nofile.rlim_cur) / 2);
    }
    max_clients_ = std::min(config_.clients.max_connections, fd_share);
    started_unix_s_ =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    if (config_.alerts) {
        alerts_ = std::make_unique<alerts::Alerts>(io_, *config_.alerts);
    }
}

Server::~Server() {
    stop();
}

// ---- stations ----

std::vector<std::filesystem::path> list_station_files(const std::filesystem::path& dir,
                                                      std::error_code& ec) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
        if (e.is_regular_file() && e.path().extension() == ".yaml") {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

void Server::probe_stations() {
    stations_.clear();
    std::error_code ec;
    const std::vector<std::filesystem::path> files = list_station_files(config_.stations, ec);
    if (ec) {
        spdlog::error("stations: {}: {}", config_.stations.string(), ec.message());
    }
    for (const auto& f : files) {
        StationInfo st{f.stem().string(), std::filesystem::absolute(f), false, "", {}, {}};
        try {
            // The checker behind `start` and `--check`: the file read once, checked whole, its
            // devices made through the plugins.
            station::Station parsed = station::load_station(st.file, &registry_);
            RealClock real;  // a probe moves nothing: connect and let go
            VirtualClock simulated;
            Clock& clock =
                parsed.simulated ? static_cast<Clock&>(simulated) : static_cast<Clock&>(real);
            drivers::StationDevices devices =
                station::make_devices(parsed, registry_, clock, station_log(st.name));
            st.online = true;
            for (drivers::Device* d : devices.all()) {
                if (auto r = d->connect(); !r) {
                    st.online = false;
                    st.reason = d->name() + ": " + r.error().describe();
                    break;
                }
            }
            for (drivers::Device* d : devices.all()) {
                d->disconnect();
            }
            st.parsed = std::move(parsed);
        } catch (const InputError& e) {
            st.errors = e.diagnostics();
            st.reason = e.summary();
        }
        if (st.online) {
            spdlog::info("station {}: {}: drivers connected", st.name, st.file.string());
        } else {
            spdlog::error("station {}: {}: not available: {}", st.name, st.file.string(),
                          st.reason);
        }
        stations_.push_back(std::move(st));
    }
    if (stations_.empty()) {
        spdlog::warn("no station files (*.yaml) in {}", config_.stations.string());
    }
}

const StationInfo* Server::station(const std::string& name) const {
    for (const auto& s : stations_) {
        if (s.name == name) {
            return &s;
        }
    }
    return nullptr;
}

std::unique_ptr<session::Session> Server::make_session(journal::SessionRecord record,
                                                       const StationInfo& st, bool resumed,
                                                       std::optional<engine::Plan> plan,
                                                       std::string& why) {
    session::SessionConfig sc;
    sc.journal = config_.database;
    sc.registry = &registry_;
    sc.station = st.name;
    sc.device_log = station_log(st.name);
    sc.suspenders = config_.suspenders;
    sc.sim_pace = config_.sim_speed;
    sc.resumed = resumed;
    // The session works from the journal's snapshot of the station, never from the file.
    try {
        sc.snapshot = session::snapshot_station(record, &registry_);
    } catch (const InputError& e) {
        why = "station " + st.name + " as the journal snapshotted it: " + e.summary();
        return nullptr;
    }
    if (!plan) {
        // Resuming: the plan is compiled again from the files, whose hashes are checked below.
        engine::CompileResult compiled =
            engine::compile_procedure(record.procedure_file, sc.snapshot.limits);
        if (!compiled.ok()) {
            why = "procedure " + record.procedure_file + ": " + compiled.errors.front().describe();
            return nullptr;
        }
        plan = std::move(compiled.plan);
    }
    sc.plan = std::move(*plan);
    if (resumed) {
        try {
            if (sha256_hex(read_yaml_text(record.station_file)) != record.station_sha256) {
                why = "the station file " + record.station_file +
                      " changed since the session started";
                return nullptr;
            }
            if (sha256_hex(session::procedure_text(sc.plan)) != record.procedure_sha256) {
                why = "the procedure files of " + record.procedure_file +
                      " changed since the session started";
                return nullptr;
            }
        } catch (const InputError& e) {
            why = "a file of the session cannot be read: " + e.summary();
            return nullptr;
        }
    }
    sc.record = std::move(record);
    return std::make_unique<session::Session>(
        std::move(sc), [this](const std::string& s, const std::string& kind,
                              const session::Json& fields) { on_event(s, kind, fields); });
}

void Server::resume_unfinished() {
    auto unfinished = journal_.unfinished_sessions();
    if (!unfinished) {
        spdlog::error("journal: {}", unfinished.error().describe());
        return;
    }
    for (auto& rec : unfinished.value()) {
        const StationInfo* st = nullptr;
        for (const auto& s : stations_) {
            if (s.file.string() == rec.station_file) {
                st = &s;
            }
        }
        std::string why;
        std::unique_ptr<session::Session> s;
        if (st == nullptr) {
            why = "its station file " + rec.station_file + " is no longer among the stations";
        } else if (std::any_of(sessions_.begin(), sessions_.end(),
                               [&](const auto& kv) { return kv.second->station() == st->name; })) {
            why = "station " + st->name + " already resumed another session";
        } else {
            s = make_session(rec, *st, true, std::nullopt, why);
        }
        if (!s) {
            spdlog::error("session {}: cannot resume: {}", rec.id, why);
            (void)journal_.mark_broken(rec.id, "cannot resume: " + why);
            continue;
        }
        spdlog::info("session {}: resuming ({} on station {})", rec.id, rec.procedure_file,
                     st->name);
        s->start();
        sessions_.emplace(rec.id, std::move(s));
    }
}

// ---- socket ----

Result<void> Server::listen() {
    const auto& path = config_.socket;
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    if (std::filesystem::exists(path)) {
        // A daemon still answering there is another gyrocald; a dead socket file is stale.
        local::socket probe(io_);
        boost::system::error_code bec;
        probe.connect(local::endpoint(path.string()), bec);
        if (!bec) {
            return make_error(Errc::invalid_state,
                              path.string() + ": another gyrocald is listening there");
        }
        std::filesystem::remove(path, ec);
    }
    try {
        acceptor_ = std::make_unique<local::acceptor>(io_, local::endpoint(path.string()));
    } catch (const boost::system::system_error& e) {
        return make_error(Errc::io, path.string() + ": cannot listen: " + e.what());
    }
    if (::chmod(path.c_str(), 0660) != 0) {
        return make_error(Errc::io, path.string() + ": chmod 0660: " + std::strerror(errno));
    }
    if (config_.socket_group) {
        const group* g = ::getgrnam(config_.socket_group->c_str());
        struct stat st {};
        if (g == nullptr) {
            spdlog::warn("socket_group {}: no such group; the socket keeps its group",
                         *config_.socket_group);
        } else if (::stat(path.c_str(), &st) == 0 && st.st_gid != g->gr_gid &&
                   ::chown(path.c_str(), static_cast<uid_t>(-1), g->gr_gid) != 0) {
            spdlog::warn("socket_group {}: {}", *config_.socket_group, std::strerror(errno));
        }
    }
    spdlog::info("listening on {} (at most {} clients)", path.string(), max_clients_);
    accept();
    return {};
}

void Server::ready() {
    sd_notify("READY=1");
    spdlog::info("ready{}", watchdog_
                                ? " (watchdog " + std::to_string(watchdog_->count() / 1000) + " ms)"
                                : "");
    tick();
}

void Server::accept() {
    acceptor_->async_accept([this](boost::system::error_code ec, local::socket s) {
        if (stopping_ || ec == asio::error::operation_aborted) {
            return;
        }
        if (ec) {
            // EMFILE/ENFILE (out of descriptors), ENOBUFS, ECONNABORTED: the listener is fine;
            // wait a little (descriptors come back as idle clients are closed) and accept again.
            // Never stop accepting: a daemon nobody can reach is as good as down.
            accept_backoff_ = std::min(std::max(accept_backoff_ * 2, std::chrono::milliseconds(10)),
                                       std::chrono::milliseconds(1000));
            if (std::chrono::steady_clock::now() - last_accept_error_log_ >
                std::chrono::seconds(10)) {
                spdlog::error("accept on {}: {}; retrying every {} ms at most (clients: {})",
                              config_.socket.string(), ec.message(), accept_backoff_.count(),
                              clients_.size());
                last_accept_error_log_ = std::chrono::steady_clock::now();
            }
            accept_timer_.expires_after(accept_backoff_);
            accept_timer_.async_wait([this](boost::system::error_code e) {
                if (!e && !stopping_) {
                    accept();
                }
            });
            return;
        }
        accept_backoff_ = std::chrono::milliseconds(0);
        auto c = std::make_shared<Client>(std::move(s));
        c->peer = peer_of(c->socket);
        clients_.insert(c);
        if (clients_.size() > max_clients_) {
            ++refused_;
            const auto now = std::chrono::steady_clock::now();
            if (now - last_refusal_log_ > std::chrono::seconds(10)) {
                spdlog::warn(
                    "client {} refused: {} connections open, the limit is {} ({} refused "
                    "since the last such line)",
                    c->peer, clients_.size() - 1, max_clients_, refused_);
                last_refusal_log_ = now;
                refused_ = 0;
            }
            send(c, control::encode_error(Json{}, ErrorCode::busy,
                                          "too many connections (" + std::to_string(max_clients_) +
                                              "); try again later"));
            c->eof = true;  // closed once the line is out
            finish_if_done(c);
        } else {
            send(c, control::encode_banner(control::current_version()));
            read(c);
        }
        accept();
    });
}

void Server::read(const std::shared_ptr<Client>& c) {
    if (c->reading || c->closed || c->eof) {
        return;
    }
    if (c->paused) {
        // The client was not read while it caught up with its replies: its unfinished line's
        // clock starts again now.
        c->paused = false;
        c->line_started = std::chrono::steady_clock::now();
    }
    c->reading = true;
    c->socket.async_read_some(
        asio::buffer(c->buffer), [this, c](boost::system::error_code ec, std::size_t n) {
            c->reading = false;
            if (c->closed) {
                return;
            }
            if (ec == asio::error::eof) {
                // `echo request | socat`: the replies to what it sent still go out.
                c->eof = true;
                process(c);
                finish_if_done(c);
                return;
            }
            if (ec) {
                drop(c, "");
                return;
            }
            const auto now = std::chrono::steady_clock::now();
            c->last_active = now;
            const bool had_partial = c->lines.buffered() > 0 || c->lines.discarding();
            auto frames = c->lines.feed(std::string_view{c->buffer.data(), n});
            const bool partial = c->lines.buffered() > 0 || c->lines.discarding();
            if (partial && (!had_partial || !frames.empty())) {
                c->line_started = now;  // a new unfinished line begins
            }
            for (auto& frame : frames) {
                c->pending.push_back(std::move(frame));
            }
            process(c);
        });
}

void Server::process(const std::shared_ptr<Client>& c) {
    // Handle what has arrived while the client keeps up with its replies; past kReadPauseBytes
    // unread, its further lines wait (and its socket is not read) until it reads.
    while (!c->closed && !c->busy && !c->pending.empty() && c->queued <= kReadPauseBytes) {
        control::Frame frame = std::move(c->pending.front());
        c->pending.pop_front();
        std::optional<std::string> reply;
        try {
            if (const auto* line = std::get_if<std::string>(&frame)) {
                reply = handle(c, *line);
            } else {
                reply = control::encode_oversized(c->lines.limit());
            }
        } catch (...) {
            // handle() answers every std::exception itself; this is the last net, so that no
            // request, whatever it throws, ends the daemon.
            spdlog::error("client {}: a request failed with an unknown exception",
                          c != nullptr ? c->peer : "the HTTP front");
            reply = control::encode_error(Json{}, ErrorCode::internal, "the request failed");
        }
        if (reply) {
            send(c, std::move(*reply));
        }
    }
    if (!c->closed && !c->busy && c->pending.empty() && c->queued <= kReadPauseBytes) {
        read(c);
    } else if (!c->closed) {
        c->paused = true;
    }
}

void Server::finish_if_done(const std::shared_ptr<Client>& c) {
    if (!c->closed && !c->busy && c->eof && c->pending.empty() && c->out.empty()) {
        drop(c, "");
    }
}

void Server::send(const std::shared_ptr<Client>& c, std::string line, bool event) {
    if (c->closed) {
        return;
    }
    // A client that asks and never reads cannot make the daemon hold its replies forever, nor
    // can many such clients together.
    const auto& lim = config_.clients;
    if (c->queued + line.size() > lim.reply_queue_bytes) {
        drop(c, "client " + c->peer + " left " + std::to_string(c->queued) +
                    " bytes of replies unread (the limit is " +
                    std::to_string(lim.reply_queue_bytes) + ")");
        return;
    }
    if (total_queued_ + line.size() > lim.total_reply_bytes) {
        drop(c, "client " + c->peer + ": the clients together left " +
                    std::to_string(total_queued_) + " bytes of replies unread (the limit is " +
                    std::to_string(lim.total_reply_bytes) + ")");
        return;
    }
    c->queued += line.size();
    total_queued_ += line.size();
    if (event) {
        c->queued_events += line.size();
    }
    c->out.push_back({std::move(line), event});
    write(c);
}

void Server::write(const std::shared_ptr<Client>& c) {
    if (c->writing || c->out.empty() || c->closed) {
        return;
    }
    c->writing = true;
    asio::async_write(c->socket, asio::buffer(c->out.front().text),
                      [this, c](boost::system::error_code ec, std::size_t) {
                          c->writing = false;
                          if (c->closed) {
                              return;
                          }
                          if (ec) {
                              drop(c, "");
                              return;
                          }
                          const std::size_t n = c->out.front().text.size();
                          c->queued -= n;
                          total_queued_ -= n;
                          if (c->out.front().event) {
                              c->queued_events -= n;
                          }
                          c->out.pop_front();
                          c->last_active = std::chrono::steady_clock::now();
                          process(c);
                          finish_if_done(c);
                          write(c);
                      });
}

void Server::drop(const std::shared_ptr<Client>& c, const std::string& why) {
    if (c->closed) {
        return;
    }
    if (!why.empty()) {
        spdlog::warn("client dropped: {}", why);
    }
    c->closed = true;
    total_queued_ -= c->queued;
    c->queued = 0;
    c->queued_events = 0;
    c->out.clear();
    c->pending.clear();
    boost::system::error_code ignored;
    c->socket.close(ignored);
    clients_.erase(c);
}

void Server::sweep_clients() {
    // Idle and half-line clients hold a descriptor each: close them (README "Control API").
    const auto now = std::chrono::steady_clock::now();
    const auto idle = std::chrono::duration<double>(config_.clients.idle_s);
    const auto partial = std::chrono::duration<double>(config_.clients.partial_line_s);
    std::vector<std::pair<std::shared_ptr<Client>, std::string>> stale;
    for (const auto& c : clients_) {
        if (!c->reading) {
            continue;  // the daemon owes it replies or has paused it: nothing to wait for
        }
        const bool unfinished = c->lines.buffered() > 0 || c->lines.discarding();
        if (unfinished && now - c->line_started > partial) {
            stale.emplace_back(c, "client " + c->peer + " left a line unfinished for more than " +
                                      format_seconds(config_.clients.partial_line_s));
        } else if (!c->subscribed && c->out.empty() && now - c->last_active > idle) {
            stale.emplace_back(c, "client " + c->peer + " was idle for more than " +
                                      format_seconds(config_.clients.idle_s));
        }
    }
    for (const auto& [c, why] : stale) {
        drop(c, why);
    }
}

void Server::on_event(const std::string& session, const std::string& kind,
                      const session::Json& fields) {
    // On the session's thread.
    if (kind != "progress" && kind != "reading") {
        spdlog::info(
            "session {}: {}{}{}", session, kind,
            fields.contains("reason") && !fields["reason"].get<std::string>().empty() ? ": " : "",
            fields.contains("reason") ? fields["reason"].get<std::string>() : "");
    }
    post_event(session, kind, fields);
}

void Server::post_event(const std::string& session, const std::string& kind,
                        const session::Json& fields) {
    // Formatted by the caller's thread, handed over to the loop.
    std::string line = control::encode_event(session, kind, fields);
    asio::post(io_, [this, session, kind, fields, line = std::move(line)] {
        if (alerts_) {
            alerts_->on_event(session, kind, fields);  // on the loop, as README "Alerts" says
        }
        broadcast(session, kind, line);
    });
}

void Server::broadcast(const std::string& session, const std::string& kind,
                       const std::string& line) {
    // The HTTP event streams: ids first, since a sink may end its own subscription.
    std::vector<std::size_t> ids;
    for (const auto& [lid, l] : listeners_) {
        if (!l.filter || *l.filter == session) {
            ids.push_back(lid);
        }
    }
    for (const auto lid : ids) {
        const auto it = listeners_.find(lid);
        if (it != listeners_.end() && !it->second.sink(kind, line)) {
            listeners_.erase(lid);
        }
    }
    std::vector<std::shared_ptr<Client>> slow;
    for (const auto& c : clients_) {
        if (!c->subscribed || (c->filter && *c->filter != session)) {
            continue;
        }
        if (c->queued_events + line.size() > config_.subscriber_queue_bytes) {
            slow.push_back(c);
            continue;
        }
        send(c, line, true);
    }
    for (const auto& c : slow) {
        drop(c, "a subscriber fell " + std::to_string(c->queued_events) +
                    " bytes behind its event stream");
    }
}

void Server::check_journal() {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_journal_check_ < std::chrono::seconds(2)) {
        return;
    }
    last_journal_check_ = now;
    const auto ok = journal_.check_file();
    if (!ok) {
        const std::string why = ok.error().message;
        if (journal_problem_ != why) {
            spdlog::error("{}", why);
            journal_problem_ = why;
        }
        for (const auto& [id, s] : sessions_) {
            s->journal_lost(why);  // each session pauses once; a paused one is left as it is
        }
    } else if (!journal_problem_.empty()) {
        spdlog::info("journal {}: the file is back and writable", journal_.path().string());
        journal_problem_.clear();
    }
    // States the sessions could not record (a full disk): recorded as soon as the journal
    // takes them; meanwhile every reply gives them from memory.
    for (auto it = unrecorded_.begin(); it != unrecorded_.end();) {
        const auto& [state, reason] = it->second;
        const auto r = state == journal::SessionState::broken
                           ? journal_.mark_broken(it->first, reason)
                           : journal_.set_state(it->first, state, reason);
        if (r) {
            spdlog::info("session {}: its state {} is recorded now", it->first,
                         journal::to_string(state));
            it = unrecorded_.erase(it);
        } else {
            ++it;
        }
    }
}

journal::SessionState Server::shown_state(const std::string& id, journal::SessionState journalled,
                                          std::string* reason) const {
    const auto it = unrecorded_.find(id);
    if (it == unrecorded_.end()) {
        return journalled;
    }
    if (reason != nullptr) {
        *reason = it->second.second + " (not yet recorded in the journal)";
    }
    return it->second.first;
}

void Server::tick() {
    sweep_clients();
    check_journal();
    if (alerts_) {
        alerts_->tick(std::chrono::steady_clock::now());  // prompt waiting, stall, summaries
    }
    // Reap ended sessions, then tell systemd we live if every session's thread does.
    for (auto it = sessions_.begin(); it != sessions_.end();) {
        if (it->second->done()) {
            it->second->join();
            const auto state = it->second->state();
            if (!stopping_ && (!journal::is_final(state) || !it->second->state_recorded())) {
                // Its thread could not record where it ended (no journal, a full disk): never
                // left "running" in the journal. Shown from memory until recorded.
                const bool final_state = journal::is_final(state);
                const std::string why = final_state
                                            ? it->second->reason()
                                            : "the session's thread ended: " + it->second->reason();
                const auto shown = final_state ? state : journal::SessionState::broken;
                const auto r = shown == journal::SessionState::broken
                                   ? journal_.mark_broken(it->first, why)
                                   : journal_.set_state(it->first, shown, why);
                if (!r) {
                    spdlog::error("session {}: {} ({}), but the journal cannot record it yet: {}",
                                  it->first, journal::to_string(shown), why, r.error().describe());
                    unrecorded_[it->first] = {shown, why};
                }
            }
            it = sessions_.erase(it);
        } else {
            ++it;
        }
    }
    if (watchdog_) {
        const auto now = std::chrono::steady_clock::now();
        bool healthy = true;
        for (const auto& [id, s] : sessions_) {
            if (now - s->heartbeat() > std::chrono::duration<double>(config_.watchdog_stall_s)) {
                spdlog::error(
                    "session {}: its thread has been silent for more than {} s; "
                    "withholding the watchdog ping",
                    id, config_.watchdog_stall_s);
                healthy = false;
            }
        }
        if (healthy && now - last_ping_ >= *watchdog_ / 2) {
            sd_notify("WATCHDOG=1");
            last_ping_ = now;
        }
    }
    // Twice a second, or four times per watchdog interval when that is shorter.
    auto period = std::chrono::microseconds(500000);
    if (watchdog_) {
        period = std::min(period, *watchdog_ / 4);
    }
    timer_.expires_after(period);
    timer_.async_wait([this](boost::system::error_code ec) {
        if (!ec && !stopping_) {
            tick();
        }
    });
}

void Server::stop() {
    if (stopping_) {
        return;
    }
    stopping_ = true;
    boost::system::error_code ignored;
    if (acceptor_) {
        acceptor_->close(ignored);
        std::error_code ec;
        std::filesystem::remove(config_.socket, ec);
    }
    timer_.cancel();
    accept_timer_.cancel();
    // A compile under way finishes (the engine's limits bound it); its reply is dropped.
    compile_pool_.stop();
    compile_pool_.join();
    for (auto& [id, s] : sessions_) {
        s->shutdown();
    }
    for (auto& [id, s] : sessions_) {
        s->join();
        spdlog::info("session {}: checkpointed ({})", id, journal::to_string(s->state()));
    }
    sessions_.clear();
    for (const auto& c : std::vector<std::shared_ptr<Client>>(clients_.begin(), clients_.end())) {
        drop(c, "");
    }
    if (alerts_) {
        alerts_->stop();
    }
}

// ---- requests ----

std::optional<std::string> Server::handle(const std::shared_ptr<Client>& c, std::string_view line) {
    const control::DecodedRequest decoded = control::decode_request(line);
    if (!decoded) {
        return control::encode_error(decoded.error());
    }
    try {
        // start and issue may answer later, off the loop: the client's further requests wait
        // for that reply (c->busy), so its replies stay in order.
        const auto later = [this, c](std::string reply) {
            c->busy = false;
            send(c, std::move(reply));
            process(c);
            finish_if_done(c);
        };
        std::optional<std::string> reply;
        if (const auto* r = std::get_if<control::StartRequest>(&decoded.request().command)) {
            c->busy = true;
            reply = start(decoded.request().id, *r, later);
        } else if (const auto* ir =
                       std::get_if<control::IssueRequest>(&decoded.request().command)) {
            c->busy = true;
            reply = issue(decoded.request().id, *ir, later);
        } else {
            return dispatch(c.get(), decoded.request());
        }
        if (reply) {
            c->busy = false;  // answered at once
        }
        return reply;
    } catch (const std::exception& e) {
        spdlog::error("request failed: {}", e.what());
        return control::encode_error(decoded.request().id, ErrorCode::internal, e.what());
    }
}

session::Session* Server::live(const Json& id, const std::string& session, const std::string& by,
                               std::string& reply) {
    const auto it = sessions_.find(session);
    if (it == sessions_.end() || it->second->done()) {
        auto rec = journal_.session(session);
        if (rec) {
            std::string why = rec.value().state_reason;
            const auto state = shown_state(session, rec.value().state, &why);
            reply = control::encode_error(id, ErrorCode::invalid_state,
                                          "session " + session + " is " +
                                              std::string{journal::to_string(state)} +
                                              (why.empty() ? "" : ": " + why));
        } else {
            reply = control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
        }
        return nullptr;
    }
    if (by != it->second->operator_name()) {
        reply = control::encode_error(id, ErrorCode::forbidden,
                                      "session " + session + " belongs to operator '" +
                                          it->second->operator_name() + "', not '" + by + "'");
        return nullptr;
    }
    return it->second.get();
}

void Server::request(std::string_view line, const ReplyFn& done) {
    const control::DecodedRequest decoded = control::decode_request(line);
    if (!decoded) {
        done(control::encode_error(decoded.error()));
        return;
    }
    const auto& req = decoded.request();
    std::optional<std::string> reply;
    try {
        if (const auto* r = std::get_if<control::StartRequest>(&req.command)) {
            reply = start(req.id, *r, done);
        } else if (const auto* ir = std::get_if<control::IssueRequest>(&req.command)) {
            reply = issue(req.id, *ir, done);
        } else {
            reply = dispatch(nullptr, req);
        }
    } catch (const std::exception& e) {
        spdlog::error("request failed: {}", e.what());
        reply = control::encode_error(req.id, ErrorCode::internal, e.what());
    }
    if (reply) {
        done(std::move(*reply));
    }
}

std::size_t Server::subscribe(const std::optional<std::string>& session, EventSink sink,
                              std::string& error) {
    if (session && !journal_.session(*session)) {
        error =
            control::encode_error(Json{}, ErrorCode::not_found, "no session '" + *session + "'");
        return 0;
    }
    const std::size_t id = next_listener_++;
    listeners_.emplace(id, Listener{session, std::move(sink)});
    return id;
}

void Server::unsubscribe(std::size_t id) {
    listeners_.erase(id);
}

std::string Server::metrics() {
    // The same bodies the socket's status and list give, so the page and the API agree.
    const Json live = Json::parse(status(Json{}, control::StatusRequest{}));
    const Json all = Json::parse(list(Json{}));
    metrics::MetricsInput in;
    in.version = control::current_version().release;
    in.start_time_s = started_unix_s_;
    in.live_sessions = live.value("sessions", Json::array());
    in.sessions = all.value("sessions", Json::array());
    in.stations = all.value("stations", Json::array());
    in.commit_latency = journal_.commit_latency();
    return metrics::render_metrics(in);
}

std::string Server::dispatch(Client* c, const control::Request& request) {
    const Json& id = request.id;
    const auto refused = [&](const session::Refusal& r) {
        return control::encode_error(id,
                                     r.kind == session::Refusal::Kind::not_found
                                         ? ErrorCode::not_found
                                         : ErrorCode::invalid_state,
                                     r.message);
    };
    return std::visit(
        [&](const auto& r) -> std::string {
            using T = std::decay_t<decltype(r)>;
            if constexpr (std::is_same_v<T, control::StartRequest> ||
                          std::is_same_v<T, control::IssueRequest>) {
                return control::encode_error(id, ErrorCode::internal, "handled apart");
            } else if constexpr (std::is_same_v<T, control::StatusRequest>) {
                return status(id, r);
            } else if constexpr (std::is_same_v<T, control::ListRequest>) {
                return list(id);
            } else if constexpr (std::is_same_v<T, control::ShowRequest>) {
                return show(id, r.session);
            } else if constexpr (std::is_same_v<T, control::ResultsRequest>) {
                return results(id, r.session);
            } else if constexpr (std::is_same_v<T, control::CertificateRequest>) {
                return certificate(id, r);
            } else if constexpr (std::is_same_v<T, control::VerifyRequest>) {
                return verify_chain(journal_, id, r.session);
            } else if constexpr (std::is_same_v<T, control::TokenCreateRequest>) {
                return token_create(tokens_, id, r, c != nullptr ? c->peer : "the HTTP front");
            } else if constexpr (std::is_same_v<T, control::TokenListRequest>) {
                return token_list(tokens_, id);
            } else if constexpr (std::is_same_v<T, control::TokenRevokeRequest>) {
                return token_revoke(tokens_, id, r, c != nullptr ? c->peer : "the HTTP front");
            } else if constexpr (std::is_same_v<T, control::SubscribeRequest>) {
                if (c == nullptr) {
                    return control::encode_error(id, ErrorCode::bad_request,
                                                 "subscribe is a stream: GET /api/v1/events");
                }
                if (r.session && !journal_.session(*r.session)) {
                    return control::encode_error(id, ErrorCode::not_found,
                                                 "no session '" + *r.session + "'");
                }
                c->subscribed = true;
                c->filter = r.session;
                return control::encode_ok(
                    id, {{"subscribed", r.session ? Json(*r.session) : Json(nullptr)}});
            } else {
                // pause, resume, abort, confirm: the live session, its operator's.
                std::string reply;
                session::Session* s = live(id, r.session, r.operator_name, reply);
                if (s == nullptr) {
                    return reply;
                }
                std::optional<session::Refusal> refusal;
                Json body{{"session", r.session}};
                if constexpr (std::is_same_v<T, control::PauseRequest>) {
                    refusal = s->pause(r.immediate);
                    body["deferred"] = !r.immediate;
                } else if constexpr (std::is_same_v<T, control::ResumeRequest>) {
                    refusal = s->resume();
                } else if constexpr (std::is_same_v<T, control::AbortRequest>) {
                    refusal = s->abort("operator " + r.operator_name);
                } else {
                    refusal = s->confirm(r.prompt_id);
                }
                if (refusal) {
                    return refused(*refusal);
                }
                body["state"] = journal::to_string(s->state());
                return control::encode_ok(id, body);
            }
        },
        request.command);
}

// ---- start: checked on the loop, compiled off it, committed on it ----

// What the compile worker makes of a start request: the station read and checked whole, and the
// plan compiled against it, or the error reply. Made off the event loop, because a station file
// and a procedure with its includes can take a second to read and compile (within the engine's
// limits), and every client and the watchdog would wait meanwhile.
struct Server::PreparedStart {
    std::optional<std::string> error;  // the reply, when the request is refused
    station::Station parsed;
    engine::CompileResult compiled;
    std::string procedure_text;
};

std::optional<std::string> Server::start(const Json& id, const control::StartRequest& r,
                                         ReplyFn done) {
    const StationInfo* st = station(r.station);
    if (st == nullptr) {
        std::string names;
        for (const auto& s : stations_) {
            names += (names.empty() ? "" : ", ") + s.name;
        }
        return control::encode_error(
            id, ErrorCode::not_found,
            "no station '" + r.station + "' (stations: " + (names.empty() ? "none" : names) + ")");
    }
    for (const auto& [sid, s] : sessions_) {
        if (s->station() == st->name && !s->done()) {
            return control::encode_error(id, ErrorCode::busy,
                                         "station " + st->name + " is running session " + sid +
                                             " (" + std::string{journal::to_string(s->state())} +
                                             "); one session per station");
        }
    }
    // The procedure: a path under the procedures folder, ".yaml" optional.
    std::filesystem::path rel{r.procedure};
    if (rel.is_absolute() ||
        std::any_of(rel.begin(), rel.end(), [](const auto& part) { return part == ".."; })) {
        return control::encode_error(id, ErrorCode::bad_request,
                                     "procedure: '" + r.procedure +
                                         "' must be a path inside the procedures folder " +
                                         config_.procedures.string());
    }
    std::filesystem::path file = config_.procedures / rel;
    if (!std::filesystem::exists(file) && file.extension() != ".yaml") {
        file += ".yaml";
    }
    if (!std::filesystem::is_regular_file(file)) {
        return control::encode_error(
            id, ErrorCode::not_found,
            "procedure: no file '" + r.procedure + "' in " + config_.procedures.string());
    }
    // The checks that need the files: on the compile worker; the reply comes back to `done`.
    const std::string station_name = st->name;
    const std::filesystem::path station_file = st->file;
    asio::post(compile_pool_,
               [this, done = std::move(done), id, r, station_name, station_file, file] {
                   auto job = std::make_shared<PreparedStart>();
                   try {
                       prepare_start(*job, id, r, station_name, station_file, file);
                   } catch (const std::exception& e) {
                       job->error = control::encode_error(id, ErrorCode::internal,
                                                          std::string{"start failed: "} + e.what());
                   } catch (...) {
                       job->error = control::encode_error(id, ErrorCode::internal, "start failed");
                   }
                   asio::post(io_, [this, done, id, r, file, job] {
                       std::string reply;
                       try {
                           reply = job->error ? *job->error : commit_start(id, r, file, *job);
                       } catch (const std::exception& e) {
                           reply = control::encode_error(id, ErrorCode::internal,
                                                         std::string{"start failed: "} + e.what());
                       }
                       done(std::move(reply));
                   });
               });
    return std::nullopt;
}

// On the compile worker: touches no member but the registry (whose factories are called from
// session threads too) and nothing of the loop's.
void Server::prepare_start(PreparedStart& job, const Json& id, const control::StartRequest& r,
                           const std::string& station_name,
                           const std::filesystem::path& station_file,
                           const std::filesystem::path& file) {
    // The station as the file is now (an edit since the probe is seen), checked whole with its
    // devices made: every problem at file:line:column, before any session or journal row.
    try {
        job.parsed = station::load_station(station_file, &registry_);
    } catch (const InputError& e) {
        job.error = control::encode_error(id, ErrorCode::invalid_state,
                                          "station " + station_name + ": " + e.summary());
        return;
    }
    job.compiled = engine::compile_procedure(file.string(), job.parsed.limits);
    if (!job.compiled.ok()) {
        std::string text;
        for (std::size_t i = 0; i < job.compiled.errors.size() && i < 5; ++i) {
            text += (i ? "; " : "") + job.compiled.errors[i].describe();
        }
        job.error = control::encode_error(
            id, ErrorCode::bad_request, "procedure " + r.procedure + " does not compile: " + text);
        return;
    }
    try {
        job.procedure_text = session::procedure_text(job.compiled.plan);
    } catch (const InputError& e) {
        job.error = control::encode_error(id, ErrorCode::bad_request,
                                          "procedure " + r.procedure + ": " + e.summary());
    }
}

// Back on the loop: the station may have been taken meanwhile; then the journal and the session.
std::string Server::commit_start(const Json& id, const control::StartRequest& r,
                                 const std::filesystem::path& file, PreparedStart& job) {
    const StationInfo* st = station(r.station);
    if (st == nullptr) {
        return control::encode_error(id, ErrorCode::not_found, "no station '" + r.station + "'");
    }
    for (const auto& [sid, s] : sessions_) {
        if (s->station() == st->name && !s->done()) {
            return control::encode_error(id, ErrorCode::busy,
                                         "station " + st->name + " is running session " + sid +
                                             " (" + std::string{journal::to_string(s->state())} +
                                             "); one session per station");
        }
    }
    station::Station& parsed = job.parsed;
    engine::CompileResult& compiled = job.compiled;
    const engine::StationLimits& limits = parsed.limits;

    if (r.unattended) {
        if (const auto why = needs_operator(compiled.plan)) {
            return control::encode_error(
                id, ErrorCode::invalid_state,
                "an unattended session cannot need an operator, but " + *why +
                    (limits.motorised_pointing ? "" : " (the table cannot point its own axis)"));
        }
    }
    // A standard past its due date stops the session before it starts, unless the operator
    // overrides it with a reason, which is journalled and printed on the certificate.
    const std::string today = session::utc_date();
    std::vector<report::OverrideRecord> overrides;
    std::string overdue;
    for (const auto& d : station::standards_due(parsed.standards, today)) {
        overdue += (overdue.empty() ? "" : "; ") + station::describe_due(d);
        if (r.override_reason) {
            overrides.push_back({station::describe_due(d), *r.override_reason, r.operator_name});
        }
    }
    if (!overdue.empty() && !r.override_reason) {
        return control::encode_error(id, ErrorCode::invalid_state,
                                     "station " + st->name + ": " + overdue +
                                         ": a standard past its due date is refused (the "
                                         "field override gives the reason to run it anyway)");
    }
    journal::SessionRecord rec;
    rec.id = new_session_id(st->name);
    rec.instrument_manufacturer = r.manufacturer;
    rec.customer_name = r.customer;
    rec.customer_address = r.customer_address;
    rec.language = r.language;
    rec.overrides = session::overrides_text(overrides);
    if (config_.laboratory) {
        rec.laboratory_file = config_.laboratory->file;
        rec.laboratory_snapshot = config_.laboratory->text;
    }
    rec.state = journal::SessionState::running;
    rec.station_file = st->file.string();
    rec.station_snapshot = parsed.text;  // exactly the text checked above
    rec.station_sha256 = parsed.sha256;
    rec.procedure_file = std::filesystem::absolute(file).lexically_normal().string();
    rec.procedure_snapshot = job.procedure_text;
    rec.procedure_sha256 = sha256_hex(rec.procedure_snapshot);
    rec.instrument_model = r.instrument_model;
    rec.instrument_serial = r.instrument_serial;
    rec.operator_name = r.operator_name;
    rec.unattended = r.unattended;
    if (auto created = journal_.create_session(rec); !created) {
        return control::encode_error(id, ErrorCode::internal, created.error().describe());
    }
    auto stored = journal_.session(rec.id);
    if (stored) {
        rec = stored.value();
    }
    // README "Control API": events carry the journal's kinds, so the start (and each
    // override) goes to the subscribers as well as to the journal, before any of the
    // session's own events (the same loop queue, posted before the session's thread starts).
    std::vector<std::pair<std::string, Json>> journalled;  // kind, fields
    const auto journal_event = [&](journal::EventKind kind, const std::string& reason) {
        Json fields{{"reason", reason}, {"station_time_s", 0.0}};
        if (auto e = journal_.append_event(rec.id, kind, reason, 0.0)) {
            fields["seq"] = e.value().seq;
        }
        journalled.emplace_back(std::string{journal::to_string(kind)}, std::move(fields));
    };
    journal_event(journal::EventKind::start,
                  "operator " + rec.operator_name + ": " + r.procedure + " on " + st->name +
                      " for " + rec.instrument_model + " " + rec.instrument_serial +
                      (r.unattended ? " (unattended)" : ""));
    for (const auto& o : overrides) {
        journal_event(journal::EventKind::override,
                      o.what + ": overridden by " + o.by + ": " + o.reason);
    }
    // The plan just compiled and snapshotted is the one the session runs.
    Json reply{{"session", rec.id},
               {"state", "running"},
               {"runs", compiled.plan.runs.size()},
               {"readings", compiled.plan.readings},
               {"estimate_s", engine::estimate_duration(compiled.plan, limits)}};
    std::string why;
    auto s = make_session(rec, *st, false, std::move(compiled.plan), why);
    if (!s) {
        (void)journal_.mark_broken(rec.id, why);
        return control::encode_error(id, ErrorCode::internal, why);
    }
    spdlog::info("session {}: started by {}: {} on {}", rec.id, rec.operator_name, r.procedure,
                 st->name);
    for (const auto& [kind, fields] : journalled) {
        post_event(rec.id, kind, fields);  // not logged again: the line above says it
    }
    s->start();
    sessions_.emplace(rec.id, std::move(s));
    return control::encode_ok(id, reply);
}

std::string Server::status(const Json& id, const control::StatusRequest& r) {
    if (r.session) {
        const auto it = sessions_.find(*r.session);
        if (it != sessions_.end()) {
            return control::encode_ok(id, {{"session", it->second->status()}});
        }
        auto rec = journal_.session(*r.session);
        if (!rec) {
            return control::encode_error(id, ErrorCode::not_found,
                                         "no session '" + *r.session + "'");
        }
        // A session that is not live: what the journal knows.
        const auto& x = rec.value();
        auto readings = journal_.readings(x.id);
        std::string why =
            x.state == journal::SessionState::broken ? x.broken_reason : x.state_reason;
        const auto state = shown_state(x.id, x.state, &why);
        Json s{{"id", x.id},
               {"station", std::filesystem::path(x.station_file).stem().string()},
               {"procedure", x.procedure_file},
               {"state", journal::to_string(state)},
               {"reason", why},
               {"operator", x.operator_name},
               {"instrument", {{"model", x.instrument_model}, {"serial", x.instrument_serial}}},
               {"unattended", x.unattended},
               {"step", ""},
               {"run", {{"index", nullptr}, {"key", nullptr}, {"count", nullptr}}},
               {"progress_pct", state == journal::SessionState::finished ? 100.0 : 0.0},
               {"eta_s", 0.0},
               {"elapsed_s", nullptr},
               {"readings",
                {{"committed", readings ? readings.value().size() : 0}, {"total", nullptr}}},
               {"last_readings", Json::array()},
               {"suspenders", Json::array()},
               {"prompt", nullptr},
               {"pause_requested", false},
               {"devices", Json::array()},  // no devices outside a live session
               {"environment", nullptr}};
        return control::encode_ok(id, {{"session", s}});
    }
    Json all = Json::array();
    for (const auto& [sid, s] : sessions_) {
        all.push_back(s->status());
    }
    return control::encode_ok(id, {{"sessions", all}});
}

std::string Server::list(const Json& id) {
    Json stations = Json::array();
    for (const auto& st : stations_) {
        std::optional<std::string> current;
        for (const auto& [sid, s] : sessions_) {
            if (s->station() == st.name) {
                current = sid;
            }
        }
        stations.push_back({{"name", st.name},
                            {"file", st.file.string()},
                            {"online", st.online},
                            {"reason", st.reason},
                            {"session", current ? Json(*current) : Json(nullptr)}});
    }
    Json sessions = Json::array();
    auto all = journal_.list_sessions();
    if (!all) {
        return control::encode_error(id, ErrorCode::internal, all.error().describe());
    }
    for (const auto& s : all.value()) {
        sessions.push_back({{"id", s.id},
                            {"state", journal::to_string(shown_state(s.id, s.state))},
                            {"station", std::filesystem::path(s.station_file).stem().string()},
                            {"procedure", s.procedure_file},
                            {"instrument_model", s.instrument_model},
                            {"instrument_serial", s.instrument_serial},
                            {"operator", s.operator_name},
                            {"created_at", s.created_at},
                            {"updated_at", s.updated_at}});
    }
    return control::encode_ok(id, {{"stations", stations}, {"sessions", sessions}});
}

std::string Server::show(const Json& id, const std::string& session) {
    auto rec = journal_.session(session);
    if (!rec) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    const auto& x = rec.value();
    std::string shown_reason = x.state_reason;
    const auto state = shown_state(x.id, x.state, &shown_reason);
    Json events = Json::array();
    if (auto ev = journal_.events(session)) {
        for (const auto& e : ev.value()) {
            events.push_back(
                {{"seq", e.seq},
                 {"kind", journal::to_string(e.kind)},
                 {"reason", e.reason},
                 {"station_time_s", e.station_time_s ? Json(*e.station_time_s) : Json(nullptr)},
                 {"wall_time", e.wall_time}});
        }
    }
    std::size_t committed = 0;
    if (auto runs = journal_.committed_runs(session)) {
        committed = runs.value().size();
    }
    std::optional<std::size_t> total;
    if (const auto it = sessions_.find(session); it != sessions_.end()) {
        total = it->second->status()["run"]["count"].get<std::size_t>();
    }
    auto readings = journal_.readings(session);
    // The overrides given at start, and every certificate issued (17025 7.8.8: who, when, and
    // what a correction replaces and why).
    Json overrides = Json::array();
    for (const auto& o : session::parse_overrides(x.overrides)) {
        overrides.push_back({{"what", o.what}, {"reason", o.reason}, {"by", o.by}});
    }
    Json certificates = Json::array();
    if (auto issued = journal_.issued(session)) {
        for (const auto& c : issued.value()) {
            certificates.push_back({{"number", c.number},
                                    {"serial", c.serial},
                                    {"signatory", c.signatory},
                                    {"issued_by", c.issued_by},
                                    {"issued_at", c.issued_at},
                                    {"replaces", c.replaces},
                                    {"correction", c.correction},
                                    {"reason", c.reason}});
        }
    }
    // The devices over the committed runs: their totals, and the runs in which a device did
    // more than answer (an error, a retry, a timeout, a reconnect, a lost or damaged frame).
    Json devices = Json::array();
    Json troubled = Json::array();
    if (auto stats = journal_.device_stats(session)) {
        devices = session::stats_totals(stats.value());
        for (const auto& r : stats.value()) {
            const auto& st = r.stats;
            if (st.errors + st.timeouts + st.retries + st.reconnects + st.frames_lost +
                        st.frames_duplicate + st.frames_late + st.garbage + st.bad_checksums >
                    0 ||
                !st.last_error.empty()) {
                Json j{{"run_key", r.run_key}, {"role", r.role}, {"device", r.device}};
                j.update(session::stats_json(st, false));
                troubled.push_back(std::move(j));
            }
        }
    }
    return control::encode_ok(
        id, {{"session",
              {{"id", x.id},
               {"state", journal::to_string(state)},
               {"reason", shown_reason},
               {"station", std::filesystem::path(x.station_file).stem().string()},
               {"station_file", x.station_file},
               {"station_sha256", x.station_sha256},
               {"procedure_file", x.procedure_file},
               {"procedure_sha256", x.procedure_sha256},
               {"instrument_model", x.instrument_model},
               {"instrument_serial", x.instrument_serial},
               {"operator", x.operator_name},
               {"unattended", x.unattended},
               {"created_at", x.created_at},
               {"updated_at", x.updated_at},
               {"broken_reason", x.broken_reason},
               {"manufacturer", x.instrument_manufacturer},
               {"customer", x.customer_name},
               {"customer_address", x.customer_address},
               {"laboratory_file", x.laboratory_file},
               {"language", x.language},
               {"overrides", overrides}}},
             {"certificates", certificates},
             {"events", events},
             {"runs", {{"committed", committed}, {"total", total ? Json(*total) : Json(nullptr)}}},
             {"readings", readings ? readings.value().size() : 0},
             {"devices", devices},
             {"device_runs", troubled}});
}

std::string Server::results(const Json& id, const std::string& session) {
    if (!journal_.session(session)) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    auto res = journal_.results(session);
    auto readings = journal_.readings(session);
    if (!res || !readings) {
        return control::encode_error(id, ErrorCode::internal,
                                     (!res ? res.error() : readings.error()).describe());
    }
    std::vector<analysis::RawReading> raw;
    for (const auto& r : readings.value()) {
        raw.push_back(r.reading);
    }
    const Json parsed = res.value() ? Json::parse(*res.value()) : Json(nullptr);
    // The same first line as the raw.csv of `gyrocal run` (session::make_outputs).
    std::ostringstream csv;
    csv << "# gyrocal raw readings: session " << session;
    if (parsed.is_object() && parsed.contains("session")) {
        csv << ", procedure " << parsed["session"]["procedure"]["name"].get<std::string>();
    }
    csv << "\n";
    analysis::write_raw_csv(csv, raw);
    Json body{{"session", session}};
    body["results"] = parsed;
    body["raw_csv"] = csv.str();
    return control::encode_ok(id, body);
}

// The current issued certificate when there is one (frozen at issue), else the draft made when
// the session finished: its PDF, or its DCC with format "xml".
std::string Server::certificate(const Json& id, const control::CertificateRequest& r) {
    const std::string& session = r.session;
    auto rec = journal_.session(session);
    if (!rec) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
    }
    auto issued = journal_.current_issued(session);
    if (!issued) {
        return control::encode_error(id, ErrorCode::internal, issued.error().describe());
    }
    Json body{{"session", session}};
    if (const auto& c = issued.value()) {
        body["issued"] = true;
        body["number"] = c->number;
        body["signatory"] = c->signatory;
        body["issued_at"] = c->issued_at;
        if (r.xml) {
            body["xml"] = c->xml;
        } else {
            body["pdf_base64"] = encode_base64(c->pdf);
        }
        return control::encode_ok(id, body);
    }
    body["issued"] = false;
    const auto none = [&] {
        return control::encode_error(id, ErrorCode::not_found,
                                     "session " + session + " has no certificate (it is " +
                                         std::string{journal::to_string(rec.value().state)} + ")");
    };
    if (r.xml) {
        auto xml = journal_.certificate_xml(session);
        if (!xml) {
            return control::encode_error(id, ErrorCode::internal, xml.error().describe());
        }
        if (!xml.value() || xml.value()->empty()) {
            return none();
        }
        body["xml"] = *xml.value();
        return control::encode_ok(id, body);
    }
    auto pdf = journal_.certificate(session);
    if (!pdf) {
        return control::encode_error(id, ErrorCode::internal, pdf.error().describe());
    }
    if (!pdf.value()) {
        return none();
    }
    body["pdf_base64"] = encode_base64(*pdf.value());
    return control::encode_ok(id, body);
}

std::optional<std::string> Server::issue(const Json& id, const control::IssueRequest& r,
                                         ReplyFn done) {
    if (issuing_) {
        return control::encode_error(id, ErrorCode::busy,
                                     "a certificate is being issued; each takes the next number, "
                                     "so issue again in a moment");
    }
    auto planned = plan_issue(journal_, r, config_.laboratory, session::utc_date());
    if (auto* refusal = std::get_if<IssueRefusal>(&planned)) {
        return control::encode_error(id, refusal->code, refusal->message);
    }
    auto job = std::make_shared<IssueJob>(std::get<IssueJob>(std::move(planned)));
    issuing_ = true;
    asio::post(compile_pool_, [this, done = std::move(done), id, job] {
        auto drawn = std::make_shared<Result<session::Outputs>>(
            make_error(Errc::invalid_state, "the certificate was not drawn"));
        try {
            *drawn = render_issued(*job);
        } catch (const std::exception& e) {
            *drawn = make_error(Errc::invalid_state, std::string{"issue failed: "} + e.what());
        }
        asio::post(io_, [this, done, id, job, drawn] {
            std::string reply;
            if (!*drawn) {
                reply =
                    control::encode_error(id, ErrorCode::invalid_state, drawn->error().describe());
            } else {
                journal::IssuedCertificate cert = job->issued;
                cert.pdf = drawn->value().certificate_pdf;
                cert.xml = drawn->value().certificate_xml;
                auto stored = journal_.store_issued(cert);
                if (!stored) {
                    reply = control::encode_error(id, ErrorCode::invalid_state,
                                                  stored.error().describe());
                } else {
                    const auto& s = stored.value();
                    spdlog::info(
                        "session {}: certificate {} issued by {}{}", s.session_id, s.number,
                        s.signatory,
                        s.replaces.empty() ? "" : " (" + s.correction + " of " + s.replaces + ")");
                    reply = control::encode_ok(id, {{"session", s.session_id},
                                                    {"number", s.number},
                                                    {"serial", s.serial},
                                                    {"signatory", s.signatory},
                                                    {"issued_at", s.issued_at},
                                                    {"replaces", s.replaces},
                                                    {"correction", s.correction}});
                }
            }
            issuing_ = false;
            done(std::move(reply));
        });
    });
    return std::nullopt;
}

}  // namespace gyrocal::daemon
