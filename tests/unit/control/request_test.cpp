// Request decoding: every verb with its fields, and each way a line can be wrong answered with
// the right code and a message that names what is wrong. Expected values are worked out by
// hand from the request schema in request.hpp.

#include "gyrocal/control/request.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace gyrocal::control {
namespace {

using ::testing::HasSubstr;

Request decode_ok(const std::string& line) {
    const auto decoded = decode_request(line);
    EXPECT_TRUE(decoded.ok()) << line << " -> " << decoded.error().message;
    return decoded.ok() ? decoded.request() : Request{};
}

RequestError decode_fails(const std::string& line) {
    const auto decoded = decode_request(line);
    EXPECT_FALSE(decoded.ok()) << line;
    return decoded.ok() ? RequestError{} : decoded.error();
}

template <class T>
T command_of(const std::string& line) {
    const auto request = decode_ok(line);
    EXPECT_TRUE(std::holds_alternative<T>(request.command)) << line;
    return std::holds_alternative<T>(request.command) ? std::get<T>(request.command) : T{};
}

// --- every verb -------------------------------------------------------------------------------

TEST(DecodeRequest, Start) {
    const auto start = command_of<StartRequest>(
        R"({"id":1,"verb":"start","station":"sim","procedure":"clause7/full",)"
        R"("instrument_model":"GX-2","instrument_serial":"SN 0042","operator":"Li Wei",)"
        R"("unattended":true})");
    EXPECT_EQ(start, (StartRequest{"sim", "clause7/full", "GX-2", "SN 0042", "Li Wei", true, "", "",
                                   "", "zh-en", std::nullopt}));
}

TEST(DecodeRequest, StartTakesTheCertificatesFieldsAndAnOverride) {
    const auto start = command_of<StartRequest>(
        R"({"verb":"start","station":"s","procedure":"p","instrument_model":"m",)"
        R"("instrument_serial":"n","operator":"o","manufacturer":"ACME","customer":"C Ltd",)"
        R"("customer_address":"1 Road","language":"en","override":"booked"})");
    EXPECT_EQ(start.manufacturer, "ACME");
    EXPECT_EQ(start.customer, "C Ltd");
    EXPECT_EQ(start.customer_address, "1 Road");
    EXPECT_EQ(start.language, "en");
    EXPECT_EQ(start.override_reason, std::optional<std::string>{"booked"});
}

TEST(DecodeRequest, StartRefusesAnUnknownLanguage) {
    const auto d = decode_request(
        R"({"id":3,"verb":"start","station":"s","procedure":"p","instrument_model":"m",)"
        R"("instrument_serial":"n","operator":"o","language":"fr"})");
    ASSERT_FALSE(d);
    EXPECT_THAT(d.error().message, HasSubstr("\"language\""));
}

TEST(DecodeRequest, IssueAndItsCorrection) {
    const auto issue = command_of<IssueRequest>(
        R"({"verb":"issue","session":"s1","signatory":"Li Wei","operator":"Li Wei"})");
    EXPECT_EQ(issue, (IssueRequest{"s1", "Li Wei", "Li Wei", std::nullopt, std::nullopt,
                                   std::nullopt, false}));
    const auto fix = command_of<IssueRequest>(
        R"({"verb":"issue","session":"s1","signatory":"Li Wei","operator":"o",)"
        R"("replaces":"GC-1","correction":"amendment","reason":"typo in the customer"})");
    EXPECT_EQ(fix.replaces, std::optional<std::string>{"GC-1"});
    EXPECT_EQ(fix.correction, std::optional<std::string>{"amendment"});
}

TEST(DecodeRequest, IssueRefusesAHalfCorrectionAndAnUnknownKind) {
    auto d = decode_request(
        R"({"verb":"issue","session":"s1","signatory":"L","operator":"o","replaces":"GC-1"})");
    ASSERT_FALSE(d);
    EXPECT_THAT(d.error().message, HasSubstr("together"));
    d = decode_request(R"({"verb":"issue","session":"s1","signatory":"L","operator":"o",)"
                       R"("replaces":"GC-1","correction":"edit","reason":"r"})");
    ASSERT_FALSE(d);
    EXPECT_THAT(d.error().message, HasSubstr("\"correction\""));
}

TEST(DecodeRequest, TokenVerbs) {
    EXPECT_EQ(
        command_of<TokenCreateRequest>(R"({"verb":"token_create","name":"wall","scope":"view"})"),
        (TokenCreateRequest{"wall", "view", std::nullopt}));
    EXPECT_EQ(command_of<TokenCreateRequest>(
                  R"({"verb":"token_create","name":"p","scope":"admin","operator":"Li Wei"})"),
              (TokenCreateRequest{"p", "admin", "Li Wei"}));
    EXPECT_EQ(verb_of(decode_ok(R"({"verb":"token_list"})").command), Verb::token_list);
    EXPECT_EQ(command_of<TokenRevokeRequest>(R"({"verb":"token_revoke","name":"wall"})").name,
              "wall");
}

TEST(DecodeRequest, TokenVerbsRefuseBadFields) {
    auto e = decode_fails(R"({"verb":"token_create","name":"w","scope":"root"})");
    EXPECT_EQ(e.code, ErrorCode::bad_request);
    EXPECT_THAT(e.message, HasSubstr("\"scope\""));
    e = decode_fails(R"({"verb":"token_create","name":"w"})");
    EXPECT_THAT(e.message, HasSubstr("'scope' is missing"));
    // 65 bytes: one past the 64 of docs/control-api.md.
    e = decode_fails(R"({"verb":"token_create","scope":"view","name":")" + std::string(65, 'x') +
                     "\"}");
    EXPECT_THAT(e.message, HasSubstr("65 bytes, more than the limit of 64"));
    EXPECT_TRUE(decode_request(R"({"verb":"token_create","scope":"view","name":")" +
                               std::string(64, 'x') + "\"}"));
    e = decode_fails(R"({"verb":"token_list","name":"w"})");
    EXPECT_THAT(e.message,
                HasSubstr("unknown field 'name' for verb 'token_list' (accepted: none)"));
    e = decode_fails(R"({"verb":"token_revoke","name":"w","scope":"view"})");
    EXPECT_THAT(e.message, HasSubstr("unknown field 'scope'"));
    e = decode_fails(R"({"verb":"token_revoke","name":"a\u001b[2J"})");
    EXPECT_THAT(e.message, HasSubstr("field 'name'"));
}

TEST(DecodeRequest, StartUnattendedDefaultsToFalse) {
    const auto start = command_of<StartRequest>(
        R"({"verb":"start","station":"s","procedure":"p","instrument_model":"m",)"
        R"("instrument_serial":"n","operator":"o"})");
    EXPECT_FALSE(start.unattended);
}

TEST(DecodeRequest, StatusWithAndWithoutSession) {
    EXPECT_EQ(command_of<StatusRequest>(R"({"verb":"status"})").session, std::nullopt);
    EXPECT_EQ(command_of<StatusRequest>(R"({"verb":"status","session":"s-7"})").session,
              std::optional<std::string>{"s-7"});
}

TEST(DecodeRequest, PauseDeferredAndImmediate) {
    EXPECT_EQ(command_of<PauseRequest>(R"({"verb":"pause","session":"s1","operator":"o"})"),
              (PauseRequest{"s1", false, "o"}));
    EXPECT_EQ(command_of<PauseRequest>(
                  R"({"verb":"pause","session":"s1","immediate":true,"operator":"o"})"),
              (PauseRequest{"s1", true, "o"}));
}

TEST(DecodeRequest, ResumeAbortShowResultsCertificate) {
    EXPECT_EQ(
        command_of<ResumeRequest>(R"({"verb":"resume","session":"a","operator":"o"})").session,
        "a");
    EXPECT_EQ(command_of<AbortRequest>(R"({"verb":"abort","session":"b","operator":"o"})").session,
              "b");
    EXPECT_EQ(command_of<ShowRequest>(R"({"verb":"show","session":"c"})").session, "c");
    EXPECT_EQ(command_of<ResultsRequest>(R"({"verb":"results","session":"d"})").session, "d");
    EXPECT_EQ(command_of<ResultsRequest>(R"({"verb":"results","session":"d","static_from":7})")
                  .static_from,
              7U);
    EXPECT_EQ(command_of<VerifyRequest>(R"({"verb":"verify","session":"v"})").session, "v");
    EXPECT_EQ(command_of<CertificateRequest>(R"({"verb":"certificate","session":"e"})").session,
              "e");
}

TEST(DecodeRequest, ConfirmWithAndWithoutPromptId) {
    EXPECT_EQ(command_of<ConfirmRequest>(R"({"verb":"confirm","session":"s","operator":"o"})"),
              (ConfirmRequest{"s", std::nullopt, "o"}));
    EXPECT_EQ(command_of<ConfirmRequest>(
                  R"({"verb":"confirm","session":"s","prompt_id":"p3","operator":"o"})"),
              (ConfirmRequest{"s", "p3", "o"}));
}

TEST(DecodeRequest, ListAndSubscribe) {
    EXPECT_EQ(verb_of(decode_ok(R"({"verb":"list"})").command), Verb::list);
    EXPECT_EQ(command_of<SubscribeRequest>(R"({"verb":"subscribe"})").session, std::nullopt);
    EXPECT_EQ(command_of<SubscribeRequest>(R"({"verb":"subscribe","session":"s"})").session,
              std::optional<std::string>{"s"});
}

TEST(DecodeRequest, ListTakesThePastSessionsQuery) {
    // Issue 25 item 4: any filter or paging field makes it a query.
    const auto all = command_of<ListRequest>(R"({"verb":"list"})");
    EXPECT_FALSE(all.query());
    const auto q = command_of<ListRequest>(
        R"({"verb":"list","instrument_serial":"SN-7","date":"2026-01-05","offset":0,"limit":25})");
    EXPECT_TRUE(q.query());
    EXPECT_EQ(q.instrument_serial, std::optional<std::string>{"SN-7"});
    EXPECT_EQ(q.limit, std::optional<std::uint64_t>{25});
    EXPECT_EQ(q.offset, std::optional<std::uint64_t>{0});
    EXPECT_THAT(decode_fails(R"({"verb":"list","limit":0})").message, HasSubstr("'limit'"));
    EXPECT_THAT(decode_fails(R"({"verb":"list","limit":501})").message, HasSubstr("500"));
    EXPECT_THAT(decode_fails(R"({"verb":"list","limit":"5"})").message, HasSubstr("whole"));
    EXPECT_THAT(decode_fails(R"({"verb":"list","date":"5 Jan"})").message, HasSubstr("YYYY"));
    EXPECT_THAT(decode_fails(R"({"verb":"list","owner":"x"})").message, HasSubstr("owner"));
}

TEST(DecodeRequest, WhitespaceAroundTheObjectIsFine) {
    EXPECT_EQ(verb_of(decode_ok("  { \"verb\" : \"list\" }  ").command), Verb::list);
}

TEST(DecodeRequest, VerbNamesRoundTrip) {
    for (const auto verb : kVerbs) {
        EXPECT_EQ(parse_verb(to_string(verb)), verb);
    }
    EXPECT_EQ(parse_verb("START"), std::nullopt);  // verbs are case-sensitive
}

TEST(DecodeRequest, EncodeRequestRoundTripsEveryVerb) {
    const std::vector<Command> commands{
        StartRequest{"sim", "p", "m", "n", "o", true, "", "", "", "zh-en", std::nullopt},
        StartRequest{"sim", "p", "m", "n", "o", false, "M", "C", "A", "zh", "why"},
        StatusRequest{"s"},
        StatusRequest{},
        PauseRequest{"s", true, "o"},
        ResumeRequest{"s", "o"},
        AbortRequest{"s", "o"},
        ConfirmRequest{"s", "p1", "o"},
        ConfirmRequest{"s", std::nullopt, "o"},
        PauseRequest{"s", false, "Li Wei"},
        ResumeRequest{"s", "Li Wei"},
        AbortRequest{"s", "Li Wei"},
        ConfirmRequest{"s", "p2", "Li Wei"},
        ConfirmRequest{"s", std::nullopt, "Li Wei"},
        ListRequest{},
        ListRequest{"finished", "bench", "SN-7", "Acme", "2026-01-05", 50, 25},
        ShowRequest{"s"},
        ResultsRequest{"s"},
        ResultsRequest{"s", 200000},
        CertificateRequest{"s", false},
        CertificateRequest{"s", true},
        SubscribeRequest{},
        VerifyRequest{"s"},
        IssueRequest{"s", "Li Wei", "o", std::nullopt, std::nullopt, std::nullopt, false},
        IssueRequest{"s", "Li Wei", "o", "GC-1", "substitution", "wrong serial", false},
        IssueRequest{"s", "Li Wei", "o", std::nullopt, std::nullopt, std::nullopt, true},
        TokenCreateRequest{"wall", "view", std::nullopt},
        TokenCreateRequest{"phone", "control", "Li Wei"},
        TokenCreateRequest{"desk", "issue", "Li Wei"},
        TokenListRequest{},
        TokenRevokeRequest{"wall"},
        ReanalyseRequest{"s", "Li Wei"},
        PreflightRequest{"sim", "clause7/full"},
    };
    int n = 0;
    for (const auto& command : commands) {
        const std::string line = encode_request(Request{Json(++n), command});
        ASSERT_EQ(line.back(), '\n');
        const auto back = decode_ok(line.substr(0, line.size() - 1));
        EXPECT_EQ(back.id, Json(n));
        EXPECT_EQ(back.command, command) << line;
    }
    EXPECT_EQ(encode_request(Request{Json("a"), PauseRequest{"s9", false, "o"}}),
              "{\"id\":\"a\",\"verb\":\"pause\",\"session\":\"s9\",\"immediate\":false,"
              "\"operator\":\"o\"}\n");
}

TEST(DecodeRequest, ControlVerbsNameTheirOperator) {
    EXPECT_EQ(command_of<PauseRequest>(
                  R"({"verb":"pause","session":"s1","immediate":true,"operator":"Li Wei"})"),
              (PauseRequest{"s1", true, "Li Wei"}));
    EXPECT_EQ(command_of<ResumeRequest>(R"({"verb":"resume","session":"a","operator":"Ana"})"),
              (ResumeRequest{"a", "Ana"}));
    EXPECT_EQ(command_of<AbortRequest>(R"({"verb":"abort","session":"b","operator":"Ana"})"),
              (AbortRequest{"b", "Ana"}));
    EXPECT_EQ(command_of<ConfirmRequest>(
                  R"({"verb":"confirm","session":"c","prompt_id":"p1","operator":"Ana"})"),
              (ConfirmRequest{"c", "p1", "Ana"}));
}

// Issue 14.10: without an operator, an abort used to act on anyone's session.
TEST(DecodeRequest, ControlVerbsRequireTheOperator) {
    for (const char* verb : {"pause", "resume", "abort", "confirm"}) {
        const auto e =
            decode_fails(std::string{R"({"id":3,"verb":")"} + verb + R"(","session":"s"})");
        EXPECT_EQ(e.code, ErrorCode::bad_request) << verb;
        EXPECT_EQ(e.message, "field 'operator' is missing (expected a non-empty string)") << verb;
        EXPECT_EQ(e.id, Json(3));
    }
}

TEST(DecodeRequest, OperatorMustBeANonEmptyString) {
    EXPECT_EQ(decode_fails(R"({"verb":"abort","session":"s","operator":7})").message,
              "field 'operator' must be a non-empty string, got a number");
    EXPECT_EQ(decode_fails(R"({"verb":"pause","session":"s","operator":""})").message,
              "field 'operator' must be a non-empty string, got an empty string");
    EXPECT_EQ(decode_fails(R"({"verb":"resume","session":"s","operator":null})").message,
              "field 'operator' must be a non-empty string, got null");
    const auto confirm = decode_fails(R"({"id":4,"verb":"confirm","session":"s","operator":[]})");
    EXPECT_EQ(confirm.code, ErrorCode::bad_request);
    EXPECT_EQ(confirm.message, "field 'operator' must be a non-empty string, got an array");
    EXPECT_EQ(confirm.id, Json(4));
}

TEST(DecodeRequest, OnlyControlVerbsAcceptAnOperator) {
    EXPECT_EQ(decode_fails(R"({"verb":"show","session":"s","operator":"o"})").message,
              "unknown field 'operator' for verb 'show' (accepted: session)");
    EXPECT_EQ(decode_fails(R"({"verb":"resume","session":"s","prompt_id":"p"})").message,
              "unknown field 'prompt_id' for verb 'resume' (accepted: session, operator)");
}

TEST(DecodeRequest, EncodeWritesTheOperator) {
    EXPECT_EQ(encode_request(Request{Json(1), AbortRequest{"s9", "Ana"}}),
              "{\"id\":1,\"verb\":\"abort\",\"session\":\"s9\",\"operator\":\"Ana\"}\n");
    EXPECT_EQ(encode_request(Request{Json(3), ConfirmRequest{"s9", std::nullopt, "Ana"}}),
              "{\"id\":3,\"verb\":\"confirm\",\"session\":\"s9\",\"operator\":\"Ana\"}\n");
    EXPECT_EQ(encode_request(Request{Json(4), PauseRequest{"s9", true, "Ana"}}),
              "{\"id\":4,\"verb\":\"pause\",\"session\":\"s9\",\"immediate\":true,"
              "\"operator\":\"Ana\"}\n");
}

// --- id echo ----------------------------------------------------------------------------------

TEST(DecodeRequest, IdIsKeptForNumbersStringsAndOtherScalars) {
    EXPECT_EQ(decode_ok(R"({"id":42,"verb":"list"})").id, Json(42));
    EXPECT_EQ(decode_ok(R"({"id":-7,"verb":"list"})").id, Json(-7));
    EXPECT_EQ(decode_ok(R"({"id":2.5,"verb":"list"})").id, Json(2.5));
    EXPECT_EQ(decode_ok(R"({"id":"req-1","verb":"list"})").id, Json("req-1"));
    EXPECT_EQ(decode_ok(R"({"id":true,"verb":"list"})").id, Json(true));
    EXPECT_TRUE(decode_ok(R"({"id":null,"verb":"list"})").id.is_null());
    EXPECT_TRUE(decode_ok(R"({"verb":"list"})").id.is_null());
}

TEST(DecodeRequest, ErrorsCarryTheIdOnceItIsRead) {
    EXPECT_EQ(decode_fails(R"({"id":"x9","verb":"fly"})").id, Json("x9"));
    EXPECT_EQ(decode_fails(R"({"id":5,"verb":"pause"})").id, Json(5));
    EXPECT_TRUE(decode_fails(R"({"id":5,"verb":)").id.is_null());  // malformed: id unread
}

TEST(DecodeRequest, StructuredIdIsRefused) {
    const auto error = decode_fails(R"({"id":{"n":1},"verb":"list"})");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_EQ(error.message,
              "field 'id' must be a JSON scalar (string, number, boolean or null), got an object");
    EXPECT_TRUE(error.id.is_null());
    EXPECT_THAT(decode_fails(R"({"id":[1],"verb":"list"})").message, HasSubstr("got an array"));
}

// --- bad requests -----------------------------------------------------------------------------

TEST(DecodeRequest, GarbageIsMalformedJsonAtByteOne) {
    const auto error = decode_fails("garbage");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_THAT(error.message, HasSubstr("malformed JSON at byte 1:"));
    EXPECT_THAT(error.message, HasSubstr("invalid literal"));
}

TEST(DecodeRequest, BinaryGarbageIsMalformedJson) {
    const auto error = decode_fails(std::string{"\xff\xfe\x00\x01", 4});
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_THAT(error.message, HasSubstr("malformed JSON at byte 1:"));
}

TEST(DecodeRequest, TruncatedJsonReportsTheEndOfInput) {
    // 14 bytes; the parser fails reading byte 15, past the end.
    const auto error = decode_fails(R"({"verb":"list")");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_THAT(error.message, HasSubstr("malformed JSON at byte 15:"));
    EXPECT_THAT(error.message, HasSubstr("unexpected end of input"));
}

TEST(DecodeRequest, MissingColonReportsItsByte) {
    // {"verb" "list"}: the second string starts at byte 9 and is read through byte 14.
    EXPECT_THAT(decode_fails(R"({"verb" "list"})").message,
                HasSubstr("malformed JSON at byte 14:"));
}

TEST(DecodeRequest, NotAnObject) {
    EXPECT_EQ(decode_fails("[1,2,3]").message, "a request must be a JSON object, got an array");
    EXPECT_EQ(decode_fails("\"list\"").message, "a request must be a JSON object, got a string");
    EXPECT_EQ(decode_fails("17").code, ErrorCode::bad_request);
    EXPECT_EQ(decode_fails("null").message, "a request must be a JSON object, got null");
}

TEST(DecodeRequest, MissingVerb) {
    const auto error = decode_fails(R"({"id":1,"session":"s"})");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_THAT(error.message, HasSubstr("field 'verb' is missing"));
}

TEST(DecodeRequest, VerbOfTheWrongType) {
    const auto error = decode_fails(R"({"verb":3})");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_EQ(error.message, "field 'verb' must be a string, got a number");
}

TEST(DecodeRequest, UnknownVerbListsTheKnownOnes) {
    const auto error = decode_fails(R"({"id":1,"verb":"calibrate-everything"})");
    EXPECT_EQ(error.code, ErrorCode::unknown_verb);
    EXPECT_EQ(error.message,
              "unknown verb 'calibrate-everything' (known: start, status, pause, resume, abort, "
              "confirm, list, show, results, certificate, subscribe, verify, issue, token_create, "
              "token_list, token_revoke, reanalyse, preflight)");
}

TEST(DecodeRequest, MissingFieldIsNamedWithItsType) {
    const auto error =
        decode_fails(R"({"verb":"start","station":"sim","procedure":"p","instrument_model":"m",)"
                     R"("operator":"o"})");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_EQ(error.message, "field 'instrument_serial' is missing (expected a non-empty string)");
    EXPECT_EQ(decode_fails(R"({"verb":"abort"})").message,
              "field 'session' is missing (expected a non-empty string)");
}

TEST(DecodeRequest, FirstMissingFieldInSchemaOrder) {
    // start with no fields at all: station comes first in the schema.
    EXPECT_EQ(decode_fails(R"({"verb":"start"})").message,
              "field 'station' is missing (expected a non-empty string)");
}

TEST(DecodeRequest, WrongTypesAreNamed) {
    EXPECT_EQ(decode_fails(R"({"verb":"show","session":12})").message,
              "field 'session' must be a non-empty string, got a number");
    EXPECT_EQ(decode_fails(R"({"verb":"pause","session":"s","immediate":"yes"})").message,
              "field 'immediate' must be a boolean, got a string");
    EXPECT_EQ(decode_fails(R"({"verb":"pause","session":"s","immediate":1})").message,
              "field 'immediate' must be a boolean, got a number");
    EXPECT_EQ(decode_fails(R"({"verb":"status","session":null})").message,
              "field 'session' must be a non-empty string, got null");
    EXPECT_EQ(decode_fails(R"({"verb":"confirm","session":"s","prompt_id":["p"]})").message,
              "field 'prompt_id' must be a non-empty string, got an array");
    const auto start = decode_fails(
        R"({"verb":"start","station":"s","procedure":{"name":"p"},"instrument_model":"m",)"
        R"("instrument_serial":"n","operator":"o","unattended":"no"})");
    EXPECT_EQ(start.code, ErrorCode::bad_request);
    EXPECT_EQ(start.message, "field 'procedure' must be a non-empty string, got an object");
}

TEST(DecodeRequest, EmptyStringIsRefused) {
    EXPECT_EQ(decode_fails(R"({"verb":"resume","session":""})").message,
              "field 'session' must be a non-empty string, got an empty string");
}

TEST(DecodeRequest, UnknownFieldsAreRefused) {
    const auto error = decode_fails(R"({"id":3,"verb":"pause","sesion":"s"})");
    EXPECT_EQ(error.code, ErrorCode::bad_request);
    EXPECT_EQ(error.message,
              "unknown field 'sesion' for verb 'pause' (accepted: session, immediate, operator)");
    EXPECT_EQ(error.id, Json(3));
    EXPECT_EQ(decode_fails(R"({"verb":"token_list","session":"s"})").message,
              "unknown field 'session' for verb 'token_list' (accepted: none)");
    EXPECT_EQ(decode_fails(R"({"verb":"list","session":"s"})").message,
              "unknown field 'session' for verb 'list' (accepted: state, station, "
              "instrument_serial, customer, date, offset, limit)");
}

}  // namespace
}  // namespace gyrocal::control

// --- hostile lines (issue 14.1, 14.2, 14.8) ----------------------------------------------------

namespace gyrocal::control {
namespace {

// `{"id":1e400,...}` ended gyrocald with nlohmann's out_of_range.406 (only parse_error was
// caught). 1e400 is beyond DBL_MAX (about 1.8e308), in any field.
TEST(HostileRequest, NumberBeyondADoubleIsABadRequestNamingTheField) {
    const auto in_id = decode_fails(R"({"id":1e400,"verb":"list"})");
    EXPECT_EQ(in_id.code, ErrorCode::bad_request);
    EXPECT_THAT(in_id.message, HasSubstr("field 'id'"));
    EXPECT_THAT(in_id.message, HasSubstr("1e400"));
    const auto in_flag =
        decode_fails(R"({"verb":"pause","session":"s","operator":"o","immediate":-1e999})");
    EXPECT_THAT(in_flag.message, HasSubstr("field 'immediate'"));
    const auto nested = decode_fails(R"({"verb":"list","x":{"y":[1,2,1E+400]}})");
    EXPECT_THAT(nested.message, HasSubstr("field 'x.y[2]'"));
    // The largest double is still a number (refused for its type, not its size).
    EXPECT_THAT(decode_fails(R"({"verb":"pause","session":"s","operator":"o","immediate":1.7e308})")
                    .message,
                HasSubstr("must be a boolean"));
}

// 20,000 nested arrays overflowed the stack in basic_json's copy under ASan. The decoder stops
// at kMaxRequestDepth (64) levels while parsing.
TEST(HostileRequest, NestingPastTheLimitIsRefusedWhileParsing) {
    const std::string deep =
        R"({"verb":"list","x":)" + std::string(20000, '[') + std::string(20000, ']') + "}";
    const auto e = decode_fails(deep);
    EXPECT_EQ(e.code, ErrorCode::bad_request);
    EXPECT_THAT(e.message, HasSubstr("nests deeper than the limit of 64 levels"));
    EXPECT_THAT(e.message, HasSubstr("field 'x"));
    // 64 levels in all (the request object is the first) are accepted by the parser; the
    // verb then refuses the unknown field.
    const std::string at_limit =
        R"({"verb":"list","x":)" + std::string(63, '[') + std::string(63, ']') + "}";
    EXPECT_THAT(decode_fails(at_limit).message, HasSubstr("unknown field 'x'"));
    const std::string past =
        R"({"verb":"list","x":)" + std::string(64, '[') + std::string(64, ']') + "}";
    EXPECT_THAT(decode_fails(past).message, HasSubstr("nests deeper"));
}

TEST(HostileRequest, DuplicateFieldsAreRefused) {
    const auto e = decode_fails(R"({"verb":"list","verb":"start"})");
    EXPECT_EQ(e.message, "duplicate field 'verb' (each field once)");
}

// A name with a line feed, ESC or a syslog prefix forged log lines; "bob", NUL, "mallory" was
// stored as "bob".
TEST(HostileRequest, NamesWithControlCharactersOrNulAreRefused) {
    const auto start = [](const std::string& op) {
        return R"({"verb":"start","station":"s","procedure":"p","instrument_model":"m",)"
               R"("instrument_serial":"n","operator":")" +
               op + R"("})";
    };
    EXPECT_THAT(decode_fails(start(R"(bob\nFORGED line)")).message,
                HasSubstr("field 'operator' contains the control character U+000A at byte 3"));
    EXPECT_THAT(decode_fails(start(R"(bob\u0000mallory)")).message, HasSubstr("U+0000 at byte 3"));
    EXPECT_THAT(decode_fails(start(R"(\u001b[31mred)")).message, HasSubstr("U+001B at byte 0"));
    EXPECT_THAT(decode_fails(start(R"(a\u0085b)")).message, HasSubstr("U+0085"));  // C1 NEL
    EXPECT_THAT(decode_fails(start(R"(abc\u202Egnp.exe)")).message, HasSubstr("U+202E"));
    // The syslog prefix itself is printable; only the line break before it forged a line.
    EXPECT_TRUE(decode_request(start("<3>bob")).ok());
    EXPECT_TRUE(decode_request(start("李伟")).ok());
    const auto long_name = decode_fails(start(std::string(257, 'a')));
    EXPECT_THAT(long_name.message,
                HasSubstr("field 'operator' is 257 bytes long, more than the limit of 256"));
    EXPECT_TRUE(decode_request(start(std::string(256, 'a'))).ok());
    // Every string field is checked, not only the operator.
    EXPECT_THAT(decode_fails(R"({"verb":"abort","session":"s\tx","operator":"o"})").message,
                HasSubstr("field 'session' contains the control character U+0009"));
}

// Issue 30.5: a noncharacter in any name was accepted at start and broke the session when its
// certificate was drawn. Each name field is refused, naming the field and the code point.
TEST(HostileRequest, NoncharactersInAnyNameAreRefusedAtStart) {
    const std::string base =
        R"("verb":"start","station":"s","procedure":"p","instrument_model":"m",)"
        R"("instrument_serial":"n","operator":"o")";
    const struct {
        const char* field;
        const char* json_text;  // as a client sends it
        const char* code;
    } cases[] = {
        {"operator", R"(Li\uFFFE)", "U+FFFE"},
        {"customer", R"(ACME\uFFFF)", "U+FFFF"},
        {"instrument_serial", R"(SN\uFDD0)", "U+FDD0"},
        {"instrument_model", R"(RLG\uFDEF)", "U+FDEF"},
        {"manufacturer", R"(X\uD83F\uDFFE)", "U+1FFFE"},  // a plane-1 noncharacter
        {"customer_address", R"(Road \uFFFE 1)", "U+FFFE"},
    };
    for (const auto& c : cases) {
        std::string body = "{" + base;
        // A field already in `base` is replaced, the others added.
        const std::string key = std::string{"\""} + c.field + "\":\"";
        if (const auto at = body.find(key); at != std::string::npos) {
            const auto end = body.find('"', at + key.size());
            body.replace(at + key.size(), end - at - key.size(), c.json_text);
        } else {
            body += "," + key + c.json_text + "\"";
        }
        body += "}";
        const auto e = decode_fails(body);
        EXPECT_THAT(e.message, HasSubstr(std::string{"field '"} + c.field +
                                         "' contains the "
                                         "noncharacter " +
                                         c.code))
            << body;
    }
    // An unpaired surrogate is no character at all.
    EXPECT_FALSE(decode_request("{" + base + R"(,"customer":"A\uD800B"})").ok());
}

}  // namespace
}  // namespace gyrocal::control
