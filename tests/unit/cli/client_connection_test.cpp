// ClientConnection against the scripted fake daemon: the banner check, matching a reply to its
// request past event lines, and bounded waits.

#include "gyrocal/cli/client_connection.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fake_daemon.hpp"

namespace gyrocal::cli {
namespace {

using test::Exchange;
using test::FakeDaemon;
using test::Json;
using ::testing::HasSubstr;

ConnectOptions options_for(const FakeDaemon& daemon, std::chrono::milliseconds timeout) {
    ConnectOptions options;
    options.socket_path = daemon.socket_path();
    options.connect_timeout = std::chrono::milliseconds{2000};
    options.read_timeout = timeout;
    return options;
}

TEST(ClientConnection, ReadsTheBanner) {
    FakeDaemon daemon{{}};
    auto connection = ClientConnection::open(options_for(daemon, std::chrono::seconds{2}));
    ASSERT_TRUE(connection.ok()) << connection.error().message;
    EXPECT_EQ(connection.value()->daemon_version(), (control::Version{"0.1.0", 1, 0}));
}

TEST(ClientConnection, SkipsEventsAndOtherIdsWhileWaitingForItsReply) {
    Json stale = test::ok(Json{{"sessions", Json::array()}});
    stale["id"] = 999;  // a reply that is not ours
    FakeDaemon daemon{{Exchange{"list",
                                {test::event("s-1", "progress", {{"percent", 10.0}}), stale,
                                 test::event("s-1", "reading", {{"index", 3}}),
                                 test::ok(Json{{"stations", Json::array({"sim"})}})}}}};
    auto connection = ClientConnection::open(options_for(daemon, std::chrono::seconds{5}));
    ASSERT_TRUE(connection.ok()) << connection.error().message;
    std::vector<Json> events;
    const auto reply = connection.value()->request(control::ListRequest{}, &events);
    ASSERT_TRUE(reply.ok()) << reply.error().message;
    EXPECT_EQ(reply.value()["id"], 1);  // the first request of the connection
    EXPECT_EQ(reply.value()["ok"], true);
    EXPECT_EQ(reply.value()["stations"], Json::array({"sim"}));
    ASSERT_EQ(events.size(), 2U);
    EXPECT_EQ(events[0]["kind"], "progress");
    EXPECT_EQ(events[1]["kind"], "reading");
    ASSERT_EQ(daemon.requests().size(), 1U);
    EXPECT_EQ(daemon.requests()[0], (Json{{"id", 1}, {"verb", "list"}}));
}

TEST(ClientConnection, SecondRequestCarriesTheNextId) {
    FakeDaemon daemon{{Exchange{"status", {test::ok()}}, Exchange{"list", {test::ok()}}}};
    auto connection = ClientConnection::open(options_for(daemon, std::chrono::seconds{5}));
    ASSERT_TRUE(connection.ok()) << connection.error().message;
    ASSERT_TRUE(connection.value()->request(control::StatusRequest{}).ok());
    const auto second = connection.value()->request(control::ListRequest{});
    ASSERT_TRUE(second.ok());
    EXPECT_EQ(second.value()["id"], 2);
    EXPECT_TRUE(daemon.problems().empty());
}

TEST(ClientConnection, ASilentDaemonIsATimeoutError) {
    FakeDaemon daemon{{Exchange{"list", {}}}};  // never answers
    auto connection = ClientConnection::open(options_for(daemon, std::chrono::milliseconds{150}));
    ASSERT_TRUE(connection.ok()) << connection.error().message;
    const auto reply = connection.value()->request(control::ListRequest{});
    ASSERT_FALSE(reply.ok());
    EXPECT_EQ(reply.error().code, Errc::timeout);
}

TEST(ClientConnection, EventsKeepingTheLineBusyDoNotPostponeTheTimeout) {
    // Events come, but never the reply: the wait is bounded from the request, not per line.
    std::vector<Json> many;
    for (int i = 0; i < 5; ++i) {
        many.push_back(test::event("s-1", "progress", {{"percent", i}}));
    }
    FakeDaemon daemon{{Exchange{"list", many}}};
    auto connection = ClientConnection::open(options_for(daemon, std::chrono::milliseconds{150}));
    ASSERT_TRUE(connection.ok()) << connection.error().message;
    const auto reply = connection.value()->request(control::ListRequest{});
    ASSERT_FALSE(reply.ok());
    EXPECT_EQ(reply.error().code, Errc::timeout);
}

TEST(ClientConnection, RefusesAnotherProtocolMajor) {
    FakeDaemon daemon{{},
                      R"({"class":"VERSION","release":"2.3.0","proto_major":2,"proto_minor":1})"
                      "\n"};
    const auto connection = ClientConnection::open(options_for(daemon, std::chrono::seconds{2}));
    ASSERT_FALSE(connection.ok());
    EXPECT_EQ(connection.error().code, Errc::protocol);
    EXPECT_THAT(connection.error().message, HasSubstr("control protocol 2.1"));
    EXPECT_THAT(connection.error().message, HasSubstr("this gyrocal speaks 1.0"));
}

TEST(ClientConnection, RefusesAMalformedBanner) {
    FakeDaemon daemon{{}, "hello\n"};
    const auto connection = ClientConnection::open(options_for(daemon, std::chrono::seconds{2}));
    ASSERT_FALSE(connection.ok());
    EXPECT_EQ(connection.error().code, Errc::protocol);
}

TEST(ClientConnection, NoBannerIsATimeout) {
    FakeDaemon daemon{{}, ""};
    ConnectOptions options = options_for(daemon, std::chrono::seconds{2});
    options.connect_timeout = std::chrono::milliseconds{150};
    const auto connection = ClientConnection::open(options);
    ASSERT_FALSE(connection.ok());
    EXPECT_EQ(connection.error().code, Errc::timeout);
}

TEST(ClientConnection, NoDaemonNamesTheSocket) {
    test::TempDir dir;
    ConnectOptions options;
    options.socket_path = (dir.path() / "absent.sock").string();
    const auto connection = ClientConnection::open(options);
    ASSERT_FALSE(connection.ok());
    EXPECT_EQ(connection.error().code, Errc::io);
    EXPECT_THAT(connection.error().message, HasSubstr(options.socket_path));
    EXPECT_THAT(connection.error().message, HasSubstr("systemctl status gyrocald"));
}

}  // namespace
}  // namespace gyrocal::cli
