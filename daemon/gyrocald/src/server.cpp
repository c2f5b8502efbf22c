#include "gyrocal/daemon/server.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include "client.hpp"
#include "gyrocal/alerts/alerts.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/control/banner.hpp"
#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/daemon/sd_notify.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/metrics/metrics.hpp"
#include "gyrocal/session/outputs.hpp"
#include "token_verbs.hpp"
#include "verbs.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

Server::Server(asio::io_context& io, DaemonConfig config, journal::Journal journal,
               drivers::PluginRegistry& registry)
    : io_(io),
      config_(std::move(config)),
      tokens_(tokens::TokenStore::load(config_.tokens_file)),
      journal_(std::move(journal)),
      registry_(registry),
      timer_(io),
      accept_timer_(io),
      watchdog_(watchdog_interval(), config_.watchdog_stall_s) {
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

// ---- stations and sessions ----

void Server::probe_stations() {
    stations_.clear();
    std::error_code ec;
    const std::vector<std::filesystem::path> files = list_station_files(config_.stations, ec);
    if (ec) {
        spdlog::error("stations: {}: {}", config_.stations.string(), ec.message());
    }
    for (const auto& f : files) {
        stations_.push_back(probe_station(f, registry_));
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
        } else if (sessions_.holds_station(st->name)) {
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
        sessions_.add(std::move(s));
    }
}

// ---- the daemon's life ----

void Server::ready() {
    sd_notify("READY=1");
    const auto& interval = watchdog_.interval();
    spdlog::info("ready{}",
                 interval ? " (watchdog " + std::to_string(interval->count() / 1000) + " ms)" : "");
    tick();
}

void Server::tick() {
    sweep_clients();
    check_journal();
    if (alerts_) {
        alerts_->tick(std::chrono::steady_clock::now());  // prompt waiting, stall, summaries
    }
    // Reap ended sessions, then tell systemd we live if every session's thread does.
    sessions_.reap(journal_, stopping_);
    if (!stopping_) {
        sample_environment();  // issue 24 item 5: the soak's history
    }
    const auto now = std::chrono::steady_clock::now();
    if (watchdog_.ping_due(now, sessions_.heartbeats())) {
        sd_notify("WATCHDOG=1");
        watchdog_.pinged(now);
    }
    timer_.expires_after(watchdog_.tick_period());
    timer_.async_wait([this](boost::system::error_code ec) {
        if (!ec && !stopping_) {
            tick();
        }
    });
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
        sessions_.journal_lost(why);
    } else if (!journal_problem_.empty()) {
        spdlog::info("journal {}: the file is back and writable", journal_.path().string());
        journal_problem_.clear();
    }
    // States the sessions could not record (a full disk): recorded as soon as the journal
    // takes them; meanwhile every reply gives them from memory.
    sessions_.record_pending(journal_);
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
    sessions_.shutdown_all();
    drop_all_clients();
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
        } else if (const auto* rr =
                       std::get_if<control::ReanalyseRequest>(&decoded.request().command)) {
            c->busy = true;
            reply = reanalyse(decoded.request().id, *rr, later);
        } else if (const auto* pr =
                       std::get_if<control::PreflightRequest>(&decoded.request().command)) {
            c->busy = true;
            reply = preflight(decoded.request().id, *pr, later);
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
        } else if (const auto* rr = std::get_if<control::ReanalyseRequest>(&req.command)) {
            reply = reanalyse(req.id, *rr, done);
        } else if (const auto* pr = std::get_if<control::PreflightRequest>(&req.command)) {
            reply = preflight(req.id, *pr, done);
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

std::string Server::metrics() {
    // The same bodies the socket's status and list give, so the page and the API agree.
    const Json live =
        Json::parse(status_verb(journal_, sessions_, Json{}, control::StatusRequest{}));
    const Json all =
        Json::parse(list_verb(journal_, sessions_, stations_, Json{}, control::ListRequest{}));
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
    const std::string by = c != nullptr ? c->peer : "the HTTP front";
    return std::visit(
        [&](const auto& r) -> std::string {
            using T = std::decay_t<decltype(r)>;
            if constexpr (std::is_same_v<T, control::StartRequest> ||
                          std::is_same_v<T, control::IssueRequest> ||
                          std::is_same_v<T, control::ReanalyseRequest> ||
                          std::is_same_v<T, control::PreflightRequest>) {
                return control::encode_error(id, ErrorCode::internal, "handled apart");
            } else if constexpr (std::is_same_v<T, control::StatusRequest>) {
                return status_verb(journal_, sessions_, id, r);
            } else if constexpr (std::is_same_v<T, control::ListRequest>) {
                return list_verb(journal_, sessions_, stations_, id, r);
            } else if constexpr (std::is_same_v<T, control::ShowRequest>) {
                return show_verb(journal_, sessions_, id, r.session);
            } else if constexpr (std::is_same_v<T, control::ResultsRequest>) {
                return results_verb(journal_, id, r);
            } else if constexpr (std::is_same_v<T, control::CertificateRequest>) {
                return certificate_verb(journal_, id, r);
            } else if constexpr (std::is_same_v<T, control::VerifyRequest>) {
                return verify_verb(journal_, id, r.session);
            } else if constexpr (std::is_same_v<T, control::TokenCreateRequest>) {
                return token_create(tokens_, id, r, by, config_.laboratory);
            } else if constexpr (std::is_same_v<T, control::TokenListRequest>) {
                return token_list(tokens_, id);
            } else if constexpr (std::is_same_v<T, control::TokenRevokeRequest>) {
                return token_revoke(tokens_, id, r, by);
            } else if constexpr (std::is_same_v<T, control::SubscribeRequest>) {
                if (c == nullptr) {
                    return control::encode_error(id, ErrorCode::bad_request,
                                                 "subscribe is a stream: GET /api/v1/events");
                }
                return subscribe_client(*c, id, r);
            } else {
                // pause, resume, abort, confirm: the live session, its operator's.
                return command_verb(journal_, sessions_, id, r);
            }
        },
        request.command);
}

}  // namespace gyrocal::daemon
