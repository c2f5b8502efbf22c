// The console's route table (docs/console.md "Routes"), its request lines and its statuses.
#include "gyrocal/http/routes.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "gyrocal/http/config.hpp"

namespace gyrocal::http {
namespace {

using Json = nlohmann::json;

Route ok(std::string_view method, std::string_view target) {
    auto r = route(method, target);
    EXPECT_TRUE(std::holds_alternative<Route>(r)) << method << " " << target;
    return std::holds_alternative<Route>(r) ? std::get<Route>(r) : Route{};
}

unsigned refused(std::string_view method, std::string_view target) {
    auto r = route(method, target);
    EXPECT_TRUE(std::holds_alternative<RouteError>(r)) << method << " " << target;
    return std::holds_alternative<RouteError>(r) ? std::get<RouteError>(r).status : 0;
}

TEST(HttpRoutes, EachReadRouteIsItsVerbWithAViewToken) {
    struct Row {
        std::string_view target;
        std::string_view verb;
        Shape shape;
    };
    for (const Row& row : {Row{"/api/v1/status", "status", Shape::json},
                           Row{"/api/v1/stations", "list", Shape::stations},
                           Row{"/api/v1/sessions", "list", Shape::sessions},
                           Row{"/api/v1/sessions/S1", "show", Shape::json},
                           Row{"/api/v1/sessions/S1/status", "status", Shape::json},
                           Row{"/api/v1/sessions/S1/results", "results", Shape::json},
                           Row{"/api/v1/sessions/S1/raw.csv", "results", Shape::raw_csv},
                           Row{"/api/v1/sessions/S1/certificate.pdf", "certificate", Shape::pdf},
                           Row{"/api/v1/sessions/S1/certificate.xml", "certificate", Shape::xml},
                           Row{"/api/v1/events", "subscribe", Shape::events}}) {
        const Route r = ok("GET", row.target);
        EXPECT_EQ(r.verb, row.verb) << row.target;
        EXPECT_EQ(r.shape, row.shape) << row.target;
        EXPECT_EQ(r.need, Scope::view) << row.target;
        EXPECT_FALSE(r.post);
    }
    EXPECT_EQ(ok("GET", "/api/v1/sessions/S1/results").session, "S1");
}

TEST(HttpRoutes, ControlRoutesArePostsNeedingControlAndIssueNeedsASignatorysToken) {
    for (const char* v : {"pause", "resume", "abort", "confirm"}) {
        const Route r = ok("POST", std::string{"/api/v1/sessions/S%2D1/"} + v);
        EXPECT_EQ(r.verb, v);
        EXPECT_EQ(r.need, Scope::control);
        EXPECT_EQ(r.session, "S-1");  // %2D is '-'
        EXPECT_EQ(refused("GET", std::string{"/api/v1/sessions/S1/"} + v), 405U);
    }
    const Route start = ok("POST", "/api/v1/sessions");
    EXPECT_EQ(start.verb, "start");
    EXPECT_EQ(start.success, 201U);
    EXPECT_EQ(ok("POST", "/api/v1/sessions/S1/issue").need, Scope::issue);
}

TEST(HttpRoutes, TheOpenRoutesNeedNoToken) {
    EXPECT_FALSE(ok("GET", "/healthz").need);
    EXPECT_FALSE(ok("GET", "/").need);
    EXPECT_EQ(ok("GET", "/metrics").need, Scope::view);
}

TEST(HttpRoutes, UnknownPathsMethodsAndTargetsAreRefused) {
    EXPECT_EQ(refused("GET", "/api/v2/status"), 404U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions/S1/nothing"), 404U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions/S1/raw.csv/x"), 404U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions//results"), 404U);
    EXPECT_EQ(refused("DELETE", "/api/v1/status"), 405U);
    EXPECT_EQ(refused("GET", "http://elsewhere/api/v1/status"), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/status?x=1"), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions/%zz"), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions/a%00b"), 400U);  // no NUL in a name
    EXPECT_EQ(refused("GET", "/api/v1/events?session="), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/events?session=a&x=1"), 400U);
    EXPECT_EQ(ok("GET", "/api/v1/events?session=S%201").session, "S 1");
}

TEST(HttpRoutes, ARequestLineTakesTheBodyThePathAndTheTokensOperator) {
    const Principal li{"bench", Scope::control, "Li Wei"};
    std::string why;
    const auto line =
        request_line(ok("POST", "/api/v1/sessions/S1/pause"), R"({"immediate":true})", li, why);
    ASSERT_TRUE(line) << why;
    EXPECT_EQ(line->back(), '\n');
    const Json j = Json::parse(*line);
    EXPECT_EQ(j, (Json{{"id", 1},
                       {"verb", "pause"},
                       {"session", "S1"},
                       {"immediate", true},
                       {"operator", "Li Wei"}}));
    // A GET's line has no operator; the certificate's XML asks for the format.
    const Json xml =
        Json::parse(*request_line(ok("GET", "/api/v1/sessions/S1/certificate.xml"), "", li, why));
    EXPECT_EQ(xml,
              (Json{{"id", 1}, {"verb", "certificate"}, {"session", "S1"}, {"format", "xml"}}));
}

TEST(HttpRoutes, ABodyCannotSpeakForTheTokenOrThePath) {
    const Principal p{"t", Scope::control, "Li Wei"};
    const Route pause = ok("POST", "/api/v1/sessions/S1/pause");
    std::string why;
    EXPECT_FALSE(request_line(pause, R"({"operator":"Zhang San"})", p, why));
    EXPECT_NE(why.find("token"), std::string::npos);
    EXPECT_FALSE(request_line(pause, R"({"session":"S2"})", p, why));
    EXPECT_FALSE(request_line(pause, R"({"verb":"abort"})", p, why));
    EXPECT_FALSE(request_line(pause, "[1]", p, why));
    EXPECT_FALSE(request_line(pause, "{", p, why));
    EXPECT_FALSE(request_line(ok("GET", "/api/v1/status"), "{}", p, why));
    // 65 levels of arrays: one past the control API's limit of 64.
    std::string deep = R"({"a":)" + std::string(64, '[') + std::string(64, ']') + "}";
    EXPECT_FALSE(request_line(pause, deep, p, why));
    EXPECT_NE(why.find("64"), std::string::npos);
    std::string at_limit = R"({"a":)" + std::string(63, '[') + std::string(63, ']') + "}";
    EXPECT_TRUE(request_line(pause, at_limit, p, why)) << why;
    // A byte that is no UTF-8 in the path's session id.
    EXPECT_FALSE(request_line(ok("GET", "/api/v1/sessions/%FF"), "", p, why));
}

TEST(HttpRoutes, AnIssueSignsAsTheTokensSignatory) {
    // Issue 25: the issue token's operator is the signatory (checked one when it was made), so
    // the body names neither.
    const Principal zhao{"zhao", Scope::issue, "Zhao Min"};
    const Route issue = ok("POST", "/api/v1/sessions/S1/issue");
    std::string why;
    const auto line = request_line(
        issue, R"({"replaces":"GC-2026-0001","correction":"amendment","reason":"typo"})", zhao,
        why);
    ASSERT_TRUE(line) << why;
    EXPECT_EQ(Json::parse(*line), (Json{{"id", 1},
                                        {"verb", "issue"},
                                        {"session", "S1"},
                                        {"replaces", "GC-2026-0001"},
                                        {"correction", "amendment"},
                                        {"reason", "typo"},
                                        {"operator", "Zhao Min"},
                                        {"signatory", "Zhao Min"}}));
    EXPECT_FALSE(request_line(issue, R"({"signatory":"Li Wei"})", zhao, why));
    EXPECT_NE(why.find("signatory"), std::string::npos);
}

TEST(HttpRoutes, PastSessionsTakeFiltersAndAPage) {
    const Route r = ok("GET",
                       "/api/v1/sessions?serial=SN%2D7&state=finished&customer=Acme+Ltd"
                       "&offset=50&limit=25&date=&station=bench");
    EXPECT_EQ(r.verb, "list");
    EXPECT_EQ(r.shape, Shape::sessions);
    // The empty date is no filter; the keys become the list verb's fields.
    using P = std::pair<std::string, std::string>;
    EXPECT_EQ(r.params, (std::vector<P>{{"instrument_serial", "SN-7"},
                                        {"state", "finished"},
                                        {"customer", "Acme Ltd"},
                                        {"offset", "50"},
                                        {"limit", "25"},
                                        {"station", "bench"}}));
    const Principal p{"t", Scope::view, "v"};
    std::string why;
    const Json j = Json::parse(*request_line(r, "", p, why));
    EXPECT_EQ(j, (Json{{"id", 1},
                       {"verb", "list"},
                       {"instrument_serial", "SN-7"},
                       {"state", "finished"},
                       {"customer", "Acme Ltd"},
                       {"offset", 50},
                       {"limit", 25},
                       {"station", "bench"}}));
    EXPECT_FALSE(request_line(ok("GET", "/api/v1/sessions?limit=ten"), "", p, why));
    EXPECT_EQ(refused("GET", "/api/v1/sessions?owner=x"), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions?serial=a&serial=b"), 400U);
    EXPECT_EQ(refused("GET", "/api/v1/sessions?serial=%zz"), 400U);
    EXPECT_TRUE(ok("GET", "/api/v1/sessions").params.empty());
    EXPECT_EQ(ok("GET", "/api/v1/whoami").shape, Shape::whoami);
    EXPECT_EQ(ok("GET", "/api/v1/whoami").need, Scope::view);
}

TEST(HttpRoutes, ErrorCodesMapToStatuses) {
    EXPECT_EQ(status_for("bad_request"), 400U);
    EXPECT_EQ(status_for("not_found"), 404U);
    EXPECT_EQ(status_for("busy"), 409U);
    EXPECT_EQ(status_for("invalid_state"), 409U);
    EXPECT_EQ(status_for("forbidden"), 403U);
    EXPECT_EQ(status_for("oversized"), 413U);
    EXPECT_EQ(status_for("internal"), 500U);
    EXPECT_EQ(status_for("anything else"), 500U);
}

TEST(HttpListen, HostAndPort) {
    std::string why;
    auto a = parse_listen("127.0.0.1:8470", why);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->host, "127.0.0.1");
    EXPECT_EQ(a->port, 8470);
    a = parse_listen("[::1]:0", why);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->host, "::1");
    EXPECT_EQ(a->port, 0);
    for (const char* bad :
         {"", "8470", "::1:8470", ":8470", "h:", "h:65536", "h:80x", "[::1]8470"}) {
        EXPECT_FALSE(parse_listen(bad, why)) << bad;
    }
}

// http.allow: a prefix Boost's atoi would wrap (2^32 is 0 in an int, 2^32 + 8 is 8) is refused,
// not taken as /0 (every address) or /8; the family's widths stay the bounds.
TEST(HttpAllow, APrefixIsTheNumberWrittenWithinTheFamilysWidth) {
    std::string why;
    for (const char* good : {"0.0.0.0/0", "10.1.2.0/24", "10.1.2.3/32", "::/0", "fd00::/8",
                             "::1/128", "10.0.0.0/008"}) {
        EXPECT_TRUE(valid_network(good, why)) << good << ": " << why;
    }
    for (const char* bad : {"0.0.0.0/4294967296", "10.0.0.0/4294967304", "::/4294967296",
                            "::/18446744073709551616", "10.0.0.0/33", "::/129", "10.0.0.0/",
                            "10.0.0.0", "10.0.0.0/+8", "10.0.0.0/ 8", "10.0.0.0/8/8"}) {
        why.clear();
        EXPECT_FALSE(valid_network(bad, why)) << bad;
        EXPECT_FALSE(why.empty()) << bad;
    }
}

}  // namespace
}  // namespace gyrocal::http
