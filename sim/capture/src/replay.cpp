#include "gyrocal/sim/replay.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <stdexcept>

#include "gyrocal/sim/links.hpp"
#include "sockets.hpp"

namespace gyrocal::sim {

namespace {

constexpr std::size_t kShownBytes = 40;

std::string shown(const std::uint8_t* bytes, std::size_t size) {
    if (size == 0) {
        return "nothing";
    }
    std::string s = capture_hex(bytes, std::min(size, kShownBytes));
    if (size > kShownBytes) {
        s += "… (" + std::to_string(size) + " bytes)";
    }
    return s;
}

double clock_speed(const std::string& clock) {
    if (clock == "virtual") {
        return 0.0;
    }
    if (clock.starts_with("scaled ")) {
        double v = 1.0;
        const std::string n = clock.substr(7);
        std::from_chars(n.data(), n.data() + n.size(), v);
        return v;
    }
    return 1.0;
}

bool loopback(const std::string& host) {
    return host.starts_with("127.") && host.find_first_not_of("0123456789.") == std::string::npos;
}

}  // namespace

ReplayServer::ReplayServer(Capture capture, const std::filesystem::path& runtime_dir, Report report)
    : capture_(std::move(capture)), report_(std::move(report)) {
    const CaptureHeader& h = capture_.header;
    speed_ = clock_speed(h.clock);
    // The parser has checked that the link is the table's (sim/links) and that the endpoint
    // fits its kind.
    const LinkInfo* row = find_link(h.link);
    if (row == nullptr) {
        throw std::runtime_error(capture_.file + ": link " + h.link + ": not a link");
    }
    if (row->endpoint == EndpointKind::tcp) {
        // The parser has checked the shape: "tcp HOST:PORT".
        const std::string address = h.endpoint.substr(4);
        const std::size_t colon = address.rfind(':');
        const std::string host = address.substr(0, colon);
        int port = 0;
        const std::string p = address.substr(colon + 1);
        std::from_chars(p.data(), p.data() + p.size(), port);
        if (!loopback(host)) {
            throw std::runtime_error(capture_.file + ": endpoint " + h.endpoint +
                                     ": the replayer listens on a loopback address only");
        }
        int bound = 0;
        listen_fd_ = detail::listen_tcp(host, port, &bound);
        endpoint_ = host + ":" + std::to_string(bound);
    } else if (row->endpoint == EndpointKind::can && h.endpoint == "unix") {
        seqpacket_ = true;
        endpoint_ = (runtime_dir / "can0.sock").string();
        listen_fd_ = detail::listen_unix(endpoint_);
        unlink_path_ = endpoint_;
    } else {
        throw std::runtime_error(capture_.file + ": link " + h.link + " on " + h.endpoint +
                                 ": replay serves a tcp endpoint and a can carrier on unix only");
    }
    stop_fd_ = detail::make_stop_fd();
}

ReplayServer::~ReplayServer() {
    stop();
    for (const Connection& c : connections_) {
        if (c.fd >= 0) {
            ::close(c.fd);
        }
    }
    if (listen_fd_ >= 0) {
        ::close(listen_fd_);
    }
    if (stop_fd_ >= 0) {
        ::close(stop_fd_);
    }
    if (!unlink_path_.empty()) {
        ::unlink(unlink_path_.c_str());
    }
}

void ReplayServer::start() {
    anchor_real_ = steady::now();
    thread_ = std::thread([this] { loop(); });
}

void ReplayServer::stop() {
    detail::signal_stop(stop_fd_);
    if (thread_.joinable()) {
        thread_.join();
    }
}

std::string ReplayServer::summary() const {
    const std::size_t n = capture_.records.size();
    std::lock_guard lock(summary_mutex_);
    if (failed_.load()) {
        return failure_;
    }
    if (complete_.load()) {
        return capture_.file + ": replayed all " + std::to_string(n) + " records";
    }
    return capture_.file + ": stopped before the end, at " + where(cursor_) + " (record " +
           std::to_string(cursor_ + 1) + " of " + std::to_string(n) +
           "): the host did not do everything the capture has";
}

std::string ReplayServer::where(std::size_t record, int column_offset) const {
    if (record >= capture_.records.size()) {
        return capture_.file + ": the end";
    }
    const CaptureRecord& r = capture_.records[record];
    std::string s = capture_.file + ":" + std::to_string(r.line);
    if (r.column > 0) {
        s += ":" + std::to_string(r.column + column_offset);
    }
    return s;
}

ReplayServer::Connection* ReplayServer::connection(int number) {
    const auto i = static_cast<std::size_t>(number - 1);
    return number >= 1 && i < connections_.size() ? &connections_[i] : nullptr;
}

void ReplayServer::fail(const std::string& message) {
    // Called on the thread, which holds summary_mutex_.
    if (failed_.exchange(true)) {
        return;
    }
    failure_ = message;
    for (Connection& c : connections_) {
        if (c.fd >= 0) {
            ::close(c.fd);
            c.fd = -1;
        }
    }
    report_(message + "; every connection closed");
}

void ReplayServer::anchor(std::size_t record) {
    anchor_real_ = steady::now();
    anchor_t_ns_ = capture_.records[record].t_ns;
    stalled_ = false;
}

void ReplayServer::accept_client() {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) {
        return;
    }
    if (failed_.load()) {
        ::close(fd);  // the replay has diverged: nothing it could say would be recorded
        return;
    }
    const auto opens = static_cast<std::size_t>(
        std::count_if(capture_.records.begin(), capture_.records.end(),
                      [](const auto& r) { return r.direction == CaptureDirection::opened; }));
    if (connections_.size() >= opens) {
        ::close(fd);
        fail(capture_.file + ": the host opened connection " +
             std::to_string(connections_.size() + 1) + "; the capture has " +
             std::to_string(opens) + " (no record of it)");
        return;
    }
    connections_.push_back({fd, {}, false, false});
}

void ReplayServer::read_client(std::size_t index) {
    Connection& c = connections_[index];
    std::array<std::uint8_t, 65536> buf{};
    const long n = detail::read_some(c.fd, buf.data(), buf.size());
    if (n < 0) {
        return;
    }
    if (n == 0) {
        c.eof = true;
        ::close(c.fd);
        c.fd = -1;
        return;
    }
    if (c.pending.size() + static_cast<std::size_t>(n) > kReplayMaxPendingBytes) {
        fail(capture_.file + ": connection " + std::to_string(index + 1) + ": more than " +
             std::to_string(kReplayMaxPendingBytes) +
             " bytes from the host without a match, waiting at " + where(cursor_));
        return;
    }
    c.pending.insert(c.pending.end(), buf.begin(), buf.begin() + n);
}

int ReplayServer::advance() {
    const auto& records = capture_.records;
    // Waiting for the host: a divergence once another connection has sent what the script
    // does not expect yet, or a request stays half-sent, for kReplayStallMs.
    const auto wait_for_host = [&](const CaptureRecord& r) -> int {
        const Connection* other = nullptr;
        for (std::size_t i = 0; i < connections_.size(); ++i) {
            if (static_cast<int>(i) + 1 != r.connection && !connections_[i].pending.empty()) {
                other = &connections_[i];
            }
        }
        if (other == nullptr && matched_ == 0) {
            stalled_ = false;
            return -1;
        }
        const auto now = steady::now();
        if (!stalled_) {
            stalled_ = true;
            stalled_since_ = now;
        }
        const auto waited =
            std::chrono::duration_cast<std::chrono::milliseconds>(now - stalled_since_).count();
        if (waited < kReplayStallMs) {
            return static_cast<int>(kReplayStallMs - waited);
        }
        if (other != nullptr) {
            const auto number = static_cast<int>(other - connections_.data()) + 1;
            fail(where(cursor_) + ": connection " + std::to_string(number) + ": the host sent " +
                 shown(other->pending.data(), other->pending.size()) +
                 ", of which the capture has no record here: it waits for connection " +
                 std::to_string(r.connection) + " (silent for " + std::to_string(kReplayStallMs) +
                 " ms)");
        } else {
            fail(where(cursor_, 2 * static_cast<int>(matched_)) + ": connection " +
                 std::to_string(r.connection) + ": the host sent only " + std::to_string(matched_) +
                 " of the " + std::to_string(r.bytes.size()) +
                 " bytes recorded here and nothing more for " + std::to_string(kReplayStallMs) +
                 " ms");
        }
        return -1;
    };
    const auto host_waiting = [&] {
        return std::any_of(connections_.begin(), connections_.end(), [](const Connection& c) {
            return !c.pending.empty() || (c.eof && !c.done);
        });
    };

    while (cursor_ < records.size() && !failed_.load()) {
        const CaptureRecord& r = records[cursor_];
        Connection* c = connection(r.connection);
        switch (r.direction) {
            case CaptureDirection::opened:
                if (c == nullptr) {
                    return wait_for_host(r);
                }
                anchor(cursor_);
                ++cursor_;
                continue;
            case CaptureDirection::to_device: {
                // The parser lets bytes go only on an open connection: c exists.
                const std::size_t n = std::min(c->pending.size(), r.bytes.size() - matched_);
                for (std::size_t k = 0; k < n; ++k) {
                    if (c->pending[k] != r.bytes[matched_ + k]) {
                        const std::size_t at = matched_ + k;
                        fail(where(cursor_, 2 * static_cast<int>(at)) + ": connection " +
                             std::to_string(r.connection) + ": the host sent " +
                             shown(c->pending.data(), c->pending.size()) +
                             " where the capture has " +
                             shown(r.bytes.data() + matched_, r.bytes.size() - matched_) +
                             " (they differ at byte " + std::to_string(at) +
                             " of the record): the capture has no record of this request");
                        return -1;
                    }
                }
                c->pending.erase(c->pending.begin(),
                                 c->pending.begin() + static_cast<std::ptrdiff_t>(n));
                matched_ += n;
                if (matched_ == r.bytes.size()) {
                    matched_ = 0;
                    anchor(cursor_);
                    ++cursor_;
                    continue;
                }
                if (c->eof) {
                    fail(where(cursor_) + ": connection " + std::to_string(r.connection) +
                         ": the host closed it where the capture has it send " +
                         shown(r.bytes.data() + matched_, r.bytes.size() - matched_));
                    return -1;
                }
                return wait_for_host(r);
            }
            case CaptureDirection::closed:
                if (!r.by_device) {
                    if (!c->pending.empty()) {
                        fail(where(cursor_) + ": connection " + std::to_string(r.connection) +
                             ": the host sent " + shown(c->pending.data(), c->pending.size()) +
                             " where the capture has it close the connection");
                        return -1;
                    }
                    if (!c->eof) {
                        return wait_for_host(r);
                    }
                    c->done = true;
                    anchor(cursor_);
                    ++cursor_;
                    continue;
                }
                [[fallthrough]];
            case CaptureDirection::to_host: {
                if (speed_ > 0.0 && !host_waiting()) {
                    const auto due =
                        anchor_real_ + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                           static_cast<double>(r.t_ns - anchor_t_ns_) / speed_));
                    const auto now = steady::now();
                    if (now < due) {
                        const auto ms =
                            std::chrono::duration_cast<std::chrono::milliseconds>(due - now)
                                .count();
                        return static_cast<int>(std::clamp<long long>(ms + 1, 1, 1000));
                    }
                }
                if (c->fd >= 0) {
                    if (r.direction == CaptureDirection::closed) {
                        ::close(c->fd);
                        c->fd = -1;
                        c->eof = true;
                        c->done = true;
                        c->pending.clear();
                    } else if (!detail::send_all(c->fd, r.bytes.data(), r.bytes.size())) {
                        ::close(c->fd);
                        c->fd = -1;
                        c->eof = true;
                    }
                }
                if (r.direction == CaptureDirection::closed) {
                    c->done = true;
                }
                ++cursor_;
                continue;
            }
        }
    }
    if (failed_.load()) {
        return -1;
    }
    complete_ = true;
    for (std::size_t i = 0; i < connections_.size(); ++i) {
        const Connection& c = connections_[i];
        if (!c.pending.empty()) {
            complete_ = false;
            fail(capture_.file + ": connection " + std::to_string(i + 1) + ": the host sent " +
                 shown(c.pending.data(), c.pending.size()) +
                 " after the end of the capture (line " +
                 std::to_string(records.empty() ? 0 : records.back().line) + ")");
            break;
        }
    }
    return -1;
}

void ReplayServer::loop() {
    for (;;) {
        int timeout = -1;
        {
            std::lock_guard lock(summary_mutex_);
            timeout = advance();
        }
        std::vector<pollfd> fds{{stop_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}};
        std::vector<std::size_t> which;
        for (std::size_t i = 0; i < connections_.size(); ++i) {
            if (connections_[i].fd >= 0) {
                fds.push_back({connections_[i].fd, POLLIN, 0});
                which.push_back(i);
            }
        }
        if (::poll(fds.data(), fds.size(), timeout) < 0 && errno != EINTR) {
            return;
        }
        if (fds[0].revents != 0) {
            return;
        }
        std::lock_guard lock(summary_mutex_);
        for (std::size_t k = 0; k < which.size(); ++k) {
            if (fds[2 + k].revents != 0 && !failed_.load()) {
                read_client(which[k]);
            }
        }
        if (fds[1].revents != 0) {
            accept_client();
        }
    }
}

}  // namespace gyrocal::sim
