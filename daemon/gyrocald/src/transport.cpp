// The control socket's transport (docs/control-api.md "Control API"): binding the socket, accepting
// clients (at most max_clients_, with a back-off when descriptors run out), their line framing
// (control::LineAssembler), the replies' queue with its back-pressure and caps, and the
// closing of idle and half-line clients. On the event loop only.

#include <grp.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <boost/asio/read.hpp>
#include <boost/asio/write.hpp>
#include <cstring>
#include <sstream>

#include "client.hpp"
#include "gyrocal/control/banner.hpp"
#include "gyrocal/control/reply.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using local = asio::local::stream_protocol;
using control::ErrorCode;
using control::Json;

namespace {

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

}  // namespace

// ---- the socket ----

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
    // Idle and half-line clients hold a descriptor each: close them (docs/control-api.md "Control API").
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

void Server::drop_all_clients() {
    for (const auto& c : std::vector<std::shared_ptr<Client>>(clients_.begin(), clients_.end())) {
        drop(c, "");
    }
}

}  // namespace gyrocal::daemon
