#include "gyrocal/sim/record.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <system_error>

#include "sockets.hpp"

namespace gyrocal::sim {

CaptureWriter::CaptureWriter(const std::filesystem::path& dir, const CaptureHeader& header)
    : path_(dir / (header.link + ".capture")), tmp_(dir / (header.link + ".capture.tmp")) {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (file_ == nullptr) {
        throw std::system_error(errno, std::generic_category(), "create " + tmp_.string());
    }
    append(format_capture_header(header));
}

CaptureWriter::~CaptureWriter() {
    finish();
}

void CaptureWriter::append(const std::string& text) {
    if (file_ != nullptr) {
        std::fwrite(text.data(), 1, text.size(), file_);
        bytes_ += text.size();
    }
}

void CaptureWriter::write(const CaptureRecord& record) {
    if (truncated_ || file_ == nullptr) {
        return;
    }
    const std::string text = format_capture_record(record);
    // Room is kept for the closing comment, so the file stays within the reader's limit.
    if (bytes_ + text.size() + 256 > kMaxCaptureFileBytes) {
        truncated_ = true;
        append("# truncated here: the capture reached its limit of " +
               std::to_string(kMaxCaptureFileBytes) + " bytes\n");
        return;
    }
    append(text);
}

void CaptureWriter::finish() {
    if (file_ == nullptr) {
        return;
    }
    const bool ok = std::fflush(file_) == 0;
    std::fclose(file_);
    file_ = nullptr;
    if (ok) {
        std::error_code ec;
        std::filesystem::rename(tmp_, path_, ec);
    }
}

WireTap::WireTap(Kind kind, std::unique_ptr<CaptureWriter> writer, Clock& clock)
    : kind_(kind), writer_(std::move(writer)), clock_(clock), stop_fd_(detail::make_stop_fd()) {}

WireTap::~WireTap() {
    finish();
    if (listen_fd_ >= 0) {
        ::close(listen_fd_);
    }
    if (!unlink_path_.empty()) {
        ::unlink(unlink_path_.c_str());
    }
    ::close(stop_fd_);
}

std::unique_ptr<WireTap> WireTap::tcp(const std::string& bind, int port,
                                      const std::string& server_host, int server_port,
                                      std::unique_ptr<CaptureWriter> writer, Clock& clock) {
    std::unique_ptr<WireTap> t(new WireTap(Kind::tcp, std::move(writer), clock));
    int bound = 0;
    t->listen_fd_ = detail::listen_tcp(bind, port, &bound);
    t->server_host_ = server_host;
    t->server_port_ = server_port;
    t->endpoint_ = bind + ":" + std::to_string(bound);
    return t;
}

std::unique_ptr<WireTap> WireTap::unix_socket(const std::string& path,
                                              const std::string& server_path,
                                              std::unique_ptr<CaptureWriter> writer, Clock& clock) {
    std::unique_ptr<WireTap> t(new WireTap(Kind::unix_socket, std::move(writer), clock));
    t->listen_fd_ = detail::listen_unix(path);
    t->unlink_path_ = path;
    t->server_path_ = server_path;
    t->endpoint_ = path;
    return t;
}

void WireTap::start() {
    thread_ = std::thread([this] { loop(); });
}

void WireTap::finish() {
    if (finished_) {
        return;
    }
    finished_ = true;
    detail::signal_stop(stop_fd_);
    if (thread_.joinable()) {
        thread_.join();
    }
    for (const Leg& l : legs_) {
        ::close(l.outer);
        ::close(l.inner);
    }
    legs_.clear();
    writer_->finish();
}

void WireTap::record(CaptureDirection direction, int connection, const std::uint8_t* bytes,
                     std::size_t size, bool by_device) {
    CaptureRecord r;
    r.direction = direction;
    // Microseconds: finer would only be the tap's own scheduling.
    r.t_ns = clock_.now().time_since_epoch().count() / 1000 * 1000;
    r.connection = connection;
    r.bytes.assign(bytes, bytes + size);
    r.by_device = by_device;
    writer_->write(r);
}

int WireTap::connect_server() const {
    return kind_ == Kind::tcp ? detail::connect_tcp(server_host_, server_port_)
                              : detail::connect_unix(server_path_);
}

void WireTap::accept_client() {
    const int outer = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (outer < 0) {
        return;
    }
    if (opened_ >= kMaxCaptureConnections) {
        ::close(outer);  // the capture could not describe it
        return;
    }
    int inner = -1;
    try {
        inner = connect_server();
    } catch (const std::system_error&) {
        ::close(outer);
        return;
    }
    legs_.push_back({outer, inner, ++opened_});
    record(CaptureDirection::opened, opened_, nullptr, 0);
}

bool WireTap::forward(const Leg& leg, bool from_host) {
    std::array<std::uint8_t, kMaxCaptureChunkBytes * 8> buf{};
    const int from = from_host ? leg.outer : leg.inner;
    const int to = from_host ? leg.inner : leg.outer;
    const long n = detail::read_some(from, buf.data(), buf.size());
    if (n < 0) {
        return true;
    }
    if (n == 0) {
        record(CaptureDirection::closed, leg.id, nullptr, 0, !from_host);
        return false;
    }
    const auto size = static_cast<std::size_t>(n);
    record(from_host ? CaptureDirection::to_device : CaptureDirection::to_host, leg.id, buf.data(),
           size);
    if (!detail::send_all(to, buf.data(), size)) {
        record(CaptureDirection::closed, leg.id, nullptr, 0, from_host);
        return false;
    }
    return true;
}

void WireTap::loop() {
    for (;;) {
        std::vector<pollfd> fds{{stop_fd_, POLLIN, 0}, {listen_fd_, POLLIN, 0}};
        for (const Leg& l : legs_) {
            fds.push_back({l.outer, POLLIN, 0});
            fds.push_back({l.inner, POLLIN, 0});
        }
        if (::poll(fds.data(), fds.size(), -1) < 0 && errno != EINTR) {
            return;
        }
        if (fds[0].revents != 0) {
            return;
        }
        // Legs first, in the order they poll, so the records of one wake-up keep their order.
        std::vector<int> closed;
        for (std::size_t i = 0; i < legs_.size(); ++i) {
            for (const bool from_host : {true, false}) {
                const pollfd& p = fds[2 + 2 * i + (from_host ? 0 : 1)];
                if (p.revents != 0 && !forward(legs_[i], from_host)) {
                    closed.push_back(static_cast<int>(i));
                    break;
                }
            }
        }
        for (auto it = closed.rbegin(); it != closed.rend(); ++it) {
            const Leg& l = legs_[static_cast<std::size_t>(*it)];
            ::close(l.outer);
            ::close(l.inner);
            legs_.erase(legs_.begin() + *it);
        }
        if (fds[1].revents != 0) {
            accept_client();
        }
    }
}

}  // namespace gyrocal::sim
