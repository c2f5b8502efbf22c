// Reply and event encoding: exact bytes, and the id echoed as the request gave it.

#include "gyrocal/control/reply.hpp"

#include <gtest/gtest.h>

#include <string>

#include "gyrocal/control/request.hpp"

namespace gyrocal::control {
namespace {

TEST(Reply, OkEchoesNumberAndStringIds) {
    EXPECT_EQ(encode_ok(Json(7)), "{\"id\":7,\"ok\":true}\n");
    EXPECT_EQ(encode_ok(Json("abc")), "{\"id\":\"abc\",\"ok\":true}\n");
    EXPECT_EQ(encode_ok(Json{}), "{\"id\":null,\"ok\":true}\n");
}

TEST(Reply, OkCarriesTheBodyAfterIdAndOk) {
    Json body = Json::object();
    body["session"] = "s-1";
    body["progress"] = 42;
    body["ok"] = false;  // reserved: ignored
    EXPECT_EQ(encode_ok(Json(1), body),
              "{\"id\":1,\"ok\":true,\"session\":\"s-1\",\"progress\":42}\n");
}

TEST(Reply, Error) {
    EXPECT_EQ(encode_error(Json(9), ErrorCode::busy, "station 'sim' runs session s-1"),
              "{\"id\":9,\"ok\":false,\"error\":{\"code\":\"busy\","
              "\"message\":\"station 'sim' runs session s-1\"}}\n");
}

TEST(Reply, ErrorCodesSpelling) {
    EXPECT_EQ(to_string(ErrorCode::bad_request), "bad_request");
    EXPECT_EQ(to_string(ErrorCode::unknown_verb), "unknown_verb");
    EXPECT_EQ(to_string(ErrorCode::oversized), "oversized");
    EXPECT_EQ(to_string(ErrorCode::not_found), "not_found");
    EXPECT_EQ(to_string(ErrorCode::invalid_state), "invalid_state");
    EXPECT_EQ(to_string(ErrorCode::forbidden), "forbidden");
    EXPECT_EQ(to_string(ErrorCode::internal), "internal");
}

TEST(Reply, DecodeErrorBecomesItsReplyWithTheIdEchoed) {
    const auto decoded = decode_request(R"({"id":"q1","verb":"nope"})");
    ASSERT_FALSE(decoded.ok());
    const auto line = encode_error(decoded.error());
    const auto reply = Json::parse(line);
    EXPECT_EQ(reply["id"], "q1");
    EXPECT_EQ(reply["ok"], false);
    EXPECT_EQ(reply["error"]["code"], "unknown_verb");
}

TEST(Reply, MalformedUtf8InAMessageIsReplacedNotThrown) {
    const auto line = encode_error(Json{}, ErrorCode::bad_request, "bad \xff byte");
    EXPECT_EQ(line,
              "{\"id\":null,\"ok\":false,\"error\":{\"code\":\"bad_request\","
              "\"message\":\"bad \xEF\xBF\xBD byte\"}}\n");
}

TEST(Reply, Oversized) {
    const auto reply = Json::parse(encode_oversized(65536));
    EXPECT_TRUE(reply["id"].is_null());
    EXPECT_EQ(reply["error"]["code"], "oversized");
    EXPECT_EQ(reply["error"]["message"],
              "request line exceeds 65536 bytes; it is discarded up to its newline");
}

TEST(Event, ClassSessionKindThenFields) {
    Json fields = Json::object();
    fields["step"] = "K";
    fields["run"] = 3;
    EXPECT_EQ(encode_event("s-1", "step", fields),
              "{\"class\":\"EVENT\",\"session\":\"s-1\",\"kind\":\"step\",\"step\":\"K\","
              "\"run\":3}\n");
    EXPECT_EQ(encode_event("s-2", "finish"),
              "{\"class\":\"EVENT\",\"session\":\"s-2\",\"kind\":\"finish\"}\n");
}

}  // namespace
}  // namespace gyrocal::control
