#include "fake_daemon.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <stdexcept>

#include "gyrocal/control/line_assembler.hpp"

namespace gyrocal::test {

namespace {

constexpr int kPollMs = 20;

void send_all(int fd, const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::send(fd, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
        if (n <= 0) {
            return;  // the client went away
        }
        done += static_cast<std::size_t>(n);
    }
}

}  // namespace

std::string good_banner() {
    return R"({"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":0})"
           "\n";
}

Json ok(const Json& body) {
    Json reply = Json::object();
    reply["ok"] = true;
    for (const auto& [key, value] : body.items()) {
        reply[key] = value;
    }
    return reply;
}

Json error_reply(const std::string& code, const std::string& message) {
    Json reply = Json::object();
    reply["ok"] = false;
    reply["error"] = {{"code", code}, {"message", message}};
    return reply;
}

Json event(const std::string& session, const std::string& kind, const Json& fields) {
    Json line = Json::object();
    line["class"] = "EVENT";
    line["session"] = session;
    line["kind"] = kind;
    for (const auto& [key, value] : fields.items()) {
        line[key] = value;
    }
    return line;
}

FakeDaemon::FakeDaemon(std::vector<Exchange> script, std::string banner)
    : path_((dir_.path() / "gyrocald.sock").string()),
      banner_(std::move(banner)),
      script_(std::move(script)) {
    listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::copy(path_.begin(), path_.end(), address.sun_path);
    // NOLINTNEXTLINE(cppcoreguidelines-pro-type-reinterpret-cast): the sockets API
    if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 ||
        ::listen(listen_fd_, 8) != 0) {
        ::close(listen_fd_);
        throw std::runtime_error("fake daemon: cannot listen on " + path_);
    }
    thread_ = std::thread([this] { serve(); });
}

FakeDaemon::~FakeDaemon() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
}

std::vector<Json> FakeDaemon::requests() const {
    const std::lock_guard lock{mutex_};
    return requests_;
}

std::vector<std::string> FakeDaemon::problems() const {
    const std::lock_guard lock{mutex_};
    return problems_;
}

void FakeDaemon::serve() {
    while (!stop_) {
        pollfd p{listen_fd_, POLLIN, 0};
        if (::poll(&p, 1, kPollMs) <= 0) {
            continue;
        }
        const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
        if (fd < 0) {
            continue;
        }
        ++connections_;
        serve_connection(fd);
        ::close(fd);
    }
}

void FakeDaemon::serve_connection(int fd) {
    send_all(fd, banner_);
    control::LineAssembler assembler;
    while (!stop_) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, kPollMs) <= 0) {
            continue;
        }
        char buffer[4096];
        const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
        if (n <= 0) {
            return;  // the client closed its end
        }
        for (const auto& frame :
             assembler.feed(std::string_view{buffer, static_cast<std::size_t>(n)})) {
            if (const auto* line = std::get_if<std::string>(&frame)) {
                answer(fd, *line);
            }
        }
    }
}

void FakeDaemon::answer(int fd, const std::string& line) {
    const Json request = Json::parse(line, nullptr, /*allow_exceptions=*/false);
    {
        const std::lock_guard lock{mutex_};
        if (request.is_discarded()) {
            problems_.push_back("not JSON: " + line);
            return;
        }
        requests_.push_back(request);
        if (next_ >= script_.size()) {
            problems_.push_back("unscripted request: " + line);
            return;
        }
        if (request.value("verb", std::string{}) != script_[next_].verb) {
            problems_.push_back("expected verb " + script_[next_].verb + ", got: " + line);
        }
    }
    const Exchange& exchange = script_[next_++];
    std::string bytes;
    for (const auto& out : exchange.lines) {
        if (out.contains("ok") && !out.contains("id")) {
            Json reply = Json::object();
            reply["id"] = request.value("id", Json{});
            for (const auto& [key, value] : out.items()) {
                reply[key] = value;
            }
            bytes += control::to_line(reply);
        } else {
            bytes += control::to_line(out);
        }
    }
    send_all(fd, bytes);
}

}  // namespace gyrocal::test
