// The replayer (sim::ReplayServer) against a raw client on 127.0.0.1 and on the CAN unix
// carrier: each request gets its recorded reply however the host splits it, a stream follows
// its trigger in order, and a request the capture has no record of is an error naming the
// capture's file:line:column, with the link closed at once (never a hang).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/sim/replay.hpp"

namespace gyrocal::sim {
namespace {

std::string header(const std::string& device, const std::string& protocol, const std::string& link,
                   const std::string& endpoint) {
    return "# gyrocal capture 1\n# device: " + device + "\n# protocol: " + protocol +
           "\n# link: " + link + "\n# endpoint: " + endpoint +
           "\n# date: 2026-01-05T10:00:00Z\n# config: sim.yaml\n# config_sha256: " +
           std::string(64, '0') + "\n# gyrocal: 0.3.0\n# clock: real\n#\n";
}

// 11 header lines: the first record is line 12.
const std::string kTcp = header("turntable", "modbus-tcp", "modbus_tcp", "tcp 127.0.0.1:0") +
                         "+ 0.000000 1\n"
                         "> 0.001000 1 0a0b0c\n"
                         "< 0.001200 1 1a1b\n"
                         "> 0.002000 1 0d\n"
                         "< 0.002100 1 1c\n"
                         "- 0.003000 1 host\n";

struct Reports {
    std::mutex mutex;
    std::vector<std::string> lines;
    ReplayServer::Report sink() {
        return [this](const std::string& s) {
            std::lock_guard lock(mutex);
            lines.push_back(s);
        };
    }
    std::string all() {
        std::lock_guard lock(mutex);
        std::string out;
        for (const auto& l : lines) {
            out += l + "\n";
        }
        return out;
    }
};

int connect_tcp(const std::string& endpoint) {
    const int port = std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    return fd;
}

void send_bytes(int fd, std::vector<std::uint8_t> bytes) {
    ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL),
              static_cast<ssize_t>(bytes.size()));
}

// Reads until `n` bytes have come or 2 s have passed (or the peer closed): what came.
std::vector<std::uint8_t> receive(int fd, std::size_t n, bool* closed = nullptr) {
    std::vector<std::uint8_t> out;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (out.size() < n && std::chrono::steady_clock::now() < until) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 50) <= 0) {
            continue;
        }
        std::uint8_t buf[256];
        const ssize_t r = ::recv(fd, buf, sizeof buf, 0);
        if (r <= 0) {
            if (closed != nullptr) {
                *closed = true;
            }
            break;
        }
        out.insert(out.end(), buf, buf + r);
    }
    return out;
}

TEST(ReplayServer, AnswersEachRequestWithItsRecordedReplyHoweverItIsSplit) {
    Reports reports;
    ReplayServer server(parse_capture(kTcp, "m.capture"), "/tmp", reports.sink());
    server.start();
    const int fd = connect_tcp(server.endpoint());
    send_bytes(fd, {0x0a});
    send_bytes(fd, {0x0b, 0x0c});  // one request in two writes
    EXPECT_EQ(receive(fd, 2), (std::vector<std::uint8_t>{0x1a, 0x1b}));
    send_bytes(fd, {0x0d});
    EXPECT_EQ(receive(fd, 1), (std::vector<std::uint8_t>{0x1c}));
    ::close(fd);
    for (int i = 0; i < 100 && !server.complete(); ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    server.stop();
    EXPECT_TRUE(server.complete());
    EXPECT_FALSE(server.failed());
    EXPECT_EQ(server.summary(), "m.capture: replayed all 6 records");
    EXPECT_EQ(reports.all(), "");
}

TEST(ReplayServer, ARequestWithoutARecordIsNamedAtItsLineAndColumnAndClosesTheLink) {
    Reports reports;
    ReplayServer server(parse_capture(kTcp, "m.capture"), "/tmp", reports.sink());
    server.start();
    const int fd = connect_tcp(server.endpoint());
    send_bytes(fd, {0x0a, 0x0b, 0x0f});  // the capture has 0a0b0c: byte 2 differs
    bool closed = false;
    EXPECT_TRUE(receive(fd, 1, &closed).empty());
    EXPECT_TRUE(closed);
    ::close(fd);
    server.stop();
    EXPECT_TRUE(server.failed());
    // Line 13 is "> 0.001000 1 0a0b0c": the bytes start at column 14, byte 2 at column 18.
    EXPECT_EQ(
        reports.all(),
        "m.capture:13:18: connection 1: the host sent 0a0b0f where the capture has 0a0b0c (they "
        "differ at byte 2 of the record): the capture has no record of this request; "
        "every connection closed\n");
    // A later connection is closed as soon as it is accepted.
    const int again = connect_tcp(server.endpoint());
    ::close(again);
}

TEST(ReplayServer, BytesAfterTheEndOfTheCaptureAreAnErrorNamingIt) {
    Reports reports;
    const std::string text = header("turntable", "modbus-tcp", "modbus_tcp", "tcp 127.0.0.1:0") +
                             "+ 0.000000 1\n> 0.001000 1 01\n< 0.001100 1 02\n";
    ReplayServer server(parse_capture(text, "e.capture"), "/tmp", reports.sink());
    server.start();
    const int fd = connect_tcp(server.endpoint());
    send_bytes(fd, {0x01});
    EXPECT_EQ(receive(fd, 1), (std::vector<std::uint8_t>{0x02}));
    send_bytes(fd, {0x03});
    bool closed = false;
    receive(fd, 1, &closed);
    EXPECT_TRUE(closed);
    ::close(fd);
    server.stop();
    EXPECT_EQ(reports.all(),
              "e.capture: connection 1: the host sent 03 after the end of the capture (line "
              "14); every connection closed\n");
}

TEST(ReplayServer, ACanStreamFollowsItsTriggerInRecordedOrder) {
    const std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("replay-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string frame_a(32, 'a');
    const std::string frame_b(32, 'b');
    const std::string text = header("gyro", "can", "can", "unix") +
                             "+ 0.000000 1\n"
                             "> 0.010000 1 " +
                             std::string(32, '1') +
                             "\n"
                             "< 0.010500 1 " +
                             frame_a +
                             "\n"
                             "< 0.010600 1 " +
                             frame_b + "\n";
    Reports reports;
    {
        ReplayServer server(parse_capture(text, "c.capture"), dir, reports.sink());
        EXPECT_EQ(server.endpoint(), (dir / "can0.sock").string());
        server.start();
        const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::strcpy(a.sun_path, server.endpoint().c_str());
        ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
        send_bytes(fd, std::vector<std::uint8_t>(16, 0x11));
        std::vector<std::uint8_t> first(16);
        std::vector<std::uint8_t> second(16);
        pollfd p{fd, POLLIN, 0};
        ASSERT_EQ(::poll(&p, 1, 2000), 1);
        EXPECT_EQ(::recv(fd, first.data(), 64, 0), 16);  // one frame a datagram
        ASSERT_EQ(::poll(&p, 1, 2000), 1);
        EXPECT_EQ(::recv(fd, second.data(), 64, 0), 16);
        EXPECT_EQ(first, std::vector<std::uint8_t>(16, 0xaa));
        EXPECT_EQ(second, std::vector<std::uint8_t>(16, 0xbb));
        ::close(fd);
        for (int i = 0; i < 100 && !server.complete(); ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        server.stop();
        EXPECT_TRUE(server.complete());
    }
    std::filesystem::remove_all(dir);
    EXPECT_EQ(reports.all(), "");
}

}  // namespace
}  // namespace gyrocal::sim
