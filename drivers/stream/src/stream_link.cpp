#include "gyrocal/drivers/stream/stream_link.hpp"

#include <poll.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <thread>

#include "gyrocal/drivers/serial/serial_link.hpp"

namespace gyrocal::drivers::stream {

namespace {

using SteadyClock = std::chrono::steady_clock;

class SerialStream final : public StreamLink {
  public:
    SerialStream(std::string device, std::int64_t baud) : device_(std::move(device)), baud_(baud) {}

    Result<void> open() override { return link_.open(device_, baud_); }
    void close() noexcept override { link_.close(); }
    bool is_open() const override { return link_.is_open(); }
    Result<int> reopen(std::chrono::milliseconds budget, const std::string& cause) override {
        return link_.reopen(budget, cause);
    }
    Result<void> write(const std::string& bytes) override { return link_.write(bytes); }
    Result<std::vector<std::uint8_t>> read_some(std::chrono::milliseconds wait) override {
        return link_.read_some(wait);
    }
    void discard_input() override { link_.discard_input(); }
    std::string endpoint() const override { return device_; }

  private:
    std::string device_;
    std::int64_t baud_;
    serial::SerialLink link_;
};

// TCP: Asio resolves and connects (with a deadline, run_for), then the socket is read with
// poll(2) on its descriptor, like the serial line, so one thread waits on one thing.
class TcpStream final : public StreamLink {
  public:
    TcpStream(std::string host, std::string port)
        : host_(std::move(host)), port_(std::move(port)) {}
    ~TcpStream() override { close(); }

    Result<void> open() override {
        close();
        namespace asio = boost::asio;
        using asio::ip::tcp;
        boost::system::error_code ec;
        tcp::resolver resolver(io_);
        const auto endpoints = resolver.resolve(host_, port_, ec);
        if (ec) {
            return make_error(Errc::io, endpoint() + ": cannot resolve: " + ec.message());
        }
        boost::system::error_code result = asio::error::timed_out;
        socket_ = std::make_unique<tcp::socket>(io_);
        asio::async_connect(
            *socket_, endpoints,
            [&](const boost::system::error_code& e, const tcp::endpoint&) { result = e; });
        io_.restart();
        io_.run_for(std::chrono::seconds(5));
        if (!io_.stopped()) {
            socket_->close(ec);
            io_.run();
        }
        if (result) {
            socket_.reset();
            return make_error(Errc::io, endpoint() + ": cannot connect: " + result.message());
        }
        socket_->set_option(tcp::no_delay(true), ec);
        socket_->non_blocking(true, ec);
        return {};
    }

    void close() noexcept override {
        if (socket_) {
            boost::system::error_code ec;
            socket_->shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
            socket_->close(ec);
            socket_.reset();
        }
    }

    bool is_open() const override { return socket_ != nullptr; }

    Result<int> reopen(std::chrono::milliseconds budget, const std::string& cause) override {
        close();
        const auto deadline = SteadyClock::now() + budget;
        auto wait = std::chrono::milliseconds(50);
        for (int attempt = 1;; ++attempt) {
            auto r = open();
            if (r) {
                return attempt;
            }
            if (SteadyClock::now() + wait > deadline) {
                return make_error(Errc::io,
                                  endpoint() + " " + cause + " and did not come back within " +
                                      std::to_string(budget.count()) + " ms: " + r.error().message);
            }
            std::this_thread::sleep_for(wait);
            wait = std::min(wait * 2, std::chrono::milliseconds(1000));
        }
    }

    Result<void> write(const std::string& bytes) override {
        if (!socket_) {
            return make_error(Errc::io, endpoint() + ": not connected");
        }
        std::size_t done = 0;
        const auto deadline = SteadyClock::now() + std::chrono::seconds(5);
        while (done < bytes.size()) {
            boost::system::error_code ec;
            done += socket_->write_some(
                boost::asio::buffer(bytes.data() + done, bytes.size() - done), ec);
            if (ec == boost::asio::error::would_block && SteadyClock::now() < deadline) {
                pollfd p{socket_->native_handle(), POLLOUT, 0};
                ::poll(&p, 1, 100);
                continue;
            }
            if (ec) {
                close();
                return make_error(Errc::io, endpoint() + ": write failed: " + ec.message());
            }
        }
        return {};
    }

    Result<std::vector<std::uint8_t>> read_some(std::chrono::milliseconds wait) override {
        if (!socket_) {
            return make_error(Errc::io, endpoint() + ": not connected");
        }
        pollfd p{socket_->native_handle(), POLLIN, 0};
        const int n = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, wait.count())));
        if (n <= 0) {
            return std::vector<std::uint8_t>{};
        }
        std::vector<std::uint8_t> buf(4096);
        boost::system::error_code ec;
        const std::size_t got = socket_->read_some(boost::asio::buffer(buf), ec);
        if (ec == boost::asio::error::would_block) {
            return std::vector<std::uint8_t>{};
        }
        if (ec) {
            const std::string what = ec == boost::asio::error::eof ? "end of file" : ec.message();
            close();
            return make_error(Errc::io, endpoint() + ": " + what);
        }
        buf.resize(got);
        return buf;
    }

    void discard_input() override {
        if (!socket_) {
            return;
        }
        std::vector<std::uint8_t> buf(4096);
        for (int i = 0; i < 64; ++i) {
            boost::system::error_code ec;
            const std::size_t got = socket_->read_some(boost::asio::buffer(buf), ec);
            if (ec || got == 0) {
                return;  // would_block: nothing waiting; eof is found by the next read
            }
        }
    }

    std::string endpoint() const override { return host_ + ":" + port_; }

  private:
    std::string host_;
    std::string port_;
    boost::asio::io_context io_;
    std::unique_ptr<boost::asio::ip::tcp::socket> socket_;
};

}  // namespace

std::unique_ptr<StreamLink> make_serial_link(std::string device, std::int64_t baud) {
    return std::make_unique<SerialStream>(std::move(device), baud);
}

std::unique_ptr<StreamLink> make_tcp_link(std::string host, std::string port) {
    return std::make_unique<TcpStream>(std::move(host), std::move(port));
}

}  // namespace gyrocal::drivers::stream
