// The client verbs end to end, in-process, against the scripted fake daemon: what they send,
// what they print, the files they write and their exit codes (api.md "Exit codes"). Expected
// figures are worked out by hand in the comments.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "fake_daemon.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {
namespace {

using test::Exchange;
using test::FakeDaemon;
using test::Json;
using ::testing::HasSubstr;
using ::testing::Not;

struct Outcome {
    int code = -1;
    std::string out;
    std::string err;
};

// `gyrocal --socket <the fake's> --timeout 5 <args>`
Outcome gyrocal(const FakeDaemon& daemon, std::vector<std::string> args,
                const std::string& timeout = "5") {
    args.insert(args.begin(), {"--socket", daemon.socket_path(), "--timeout", timeout});
    std::ostringstream out;
    std::ostringstream err;
    Outcome o;
    o.code = run(args, out, err);
    o.out = out.str();
    o.err = err.str();
    return o;
}

std::string slurp(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
        ++n;
    }
    return n;
}

Json running_status(const std::string& state = "running") {
    return Json{{"session",
                 {{"id", "s-1"},
                  {"station", "sim"},
                  {"procedure", "clause7/full"},
                  {"state", state},
                  {"reason", nullptr},
                  {"operator", "Li Wei"},
                  {"instrument", {{"model", "GX-2"}, {"serial", "SN 0042"}}},
                  {"unattended", false},
                  {"step", "move_to 90 deg at 60 deg/s"},
                  {"run", {{"index", 2}, {"key", "7.4/rate=60/stop=90"}, {"count", 12}}},
                  {"progress_pct", 25.5},
                  {"eta_s", 3723.0},
                  {"elapsed_s", 59.6},
                  {"readings", {{"committed", 40}, {"total", 120}}},
                  {"last_readings", Json::array()},
                  {"suspenders", Json::array({{{"condition", "temperature"},
                                               {"reason", "23.9 C above 23.5 C"},
                                               {"since_s", 75.0}}})},
                  {"prompt", {{"id", "p1"}, {"text", "Mount the instrument upside down"}}},
                  {"pause_requested", false}}}};
}

Json progress(double percent) {
    return test::event("s-1", "progress",
                       {{"percent", percent},
                        {"eta_s", 600.0},
                        {"elapsed_s", 60.0},
                        {"run", 0},
                        {"runs", 4},
                        {"readings", 1},
                        {"readings_total", 8},
                        {"step", "dwell 10 s"}});
}

// --- start, status, control -------------------------------------------------------------------

TEST(ClientCommands, StartPrintsTheSessionIdAloneAndSendsEveryField) {
    FakeDaemon daemon{{Exchange{"start",
                                {test::ok({{"session", "s-42"},
                                           {"state", "running"},
                                           {"runs", 12},
                                           {"readings", 30},
                                           {"estimate_s", 830.2}})}}}};
    const Outcome o = gyrocal(
        daemon, {"start", "--station", "sim", "--procedure", "p.yaml", "--instrument-model", "GX-2",
                 "--instrument-serial", "SN 0042", "--operator", "Li Wei", "--unattended"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, "s-42\n");
    EXPECT_THAT(o.err, HasSubstr("12 runs, 30 readings"));
    EXPECT_THAT(o.err, HasSubstr("0:13:50"));  // 830.2 s = 13 min 50.2 s
    ASSERT_EQ(daemon.requests().size(), 1U);
    EXPECT_EQ(daemon.requests()[0], (Json{{"id", 1},
                                          {"verb", "start"},
                                          {"station", "sim"},
                                          {"procedure", "p.yaml"},
                                          {"instrument_model", "GX-2"},
                                          {"instrument_serial", "SN 0042"},
                                          {"operator", "Li Wei"},
                                          {"unattended", true}}));
}

TEST(ClientCommands, StartWithoutAnOperatorIsUsageAndSendsNothing) {
    FakeDaemon daemon{{}};
    const Outcome o = gyrocal(daemon, {"start", "--station", "sim", "--procedure", "p",
                                       "--instrument-model", "m", "--instrument-serial", "n"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("--operator is required"));
    EXPECT_TRUE(o.out.empty());
    EXPECT_EQ(daemon.connections(), 0);
}

TEST(ClientCommands, StatusHumanForm) {
    FakeDaemon daemon{{Exchange{"status", {test::ok(running_status())}}}};
    const Outcome o = gyrocal(daemon, {"status", "s-1"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("state      running\n"));
    EXPECT_THAT(o.out, HasSubstr("step       move_to 90 deg at 60 deg/s\n"));
    // Wire index 2 is the third run of 12.
    EXPECT_THAT(o.out, HasSubstr("run        3/12  7.4/rate=60/stop=90\n"));
    // 3723 s = 1 h 2 min 3 s; 59.6 s rounds to 1 min.
    EXPECT_THAT(o.out, HasSubstr("progress   25.5%  ETA 1:02:03  elapsed 0:01:00\n"));
    EXPECT_THAT(o.out, HasSubstr("readings   40/120 committed\n"));
    // 75 s = 1 min 15 s.
    EXPECT_THAT(o.out, HasSubstr("suspended  temperature: 23.9 C above 23.5 C (since 0:01:15)\n"));
    EXPECT_THAT(o.out, HasSubstr("prompt     p1: Mount the instrument upside down\n"));
    EXPECT_THAT(o.out, HasSubstr("confirm with: gyrocal confirm s-1 --prompt p1\n"));
    EXPECT_EQ(daemon.requests().at(0), (Json{{"id", 1}, {"verb", "status"}, {"session", "s-1"}}));
}

TEST(ClientCommands, StatusJsonIsTheReplyBody) {
    FakeDaemon daemon{{Exchange{"status", {test::ok(running_status())}}}};
    const Outcome o = gyrocal(daemon, {"status", "s-1", "--json"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const Json body = Json::parse(o.out);
    EXPECT_EQ(body, running_status());  // no "id", no "ok"
}

TEST(ClientCommands, StatusOfNoLiveSessions) {
    FakeDaemon daemon{{Exchange{"status", {test::ok({{"sessions", Json::array()}})}}}};
    const Outcome o = gyrocal(daemon, {"status"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, "no live sessions\n");
    EXPECT_EQ(daemon.requests().at(0), (Json{{"id", 1}, {"verb", "status"}}));
}

TEST(ClientCommands, ErrorReplyExitsOneWithItsMessage) {
    FakeDaemon daemon{{Exchange{
        "pause", {test::error_reply("forbidden", "session s-1 belongs to operator Ana")}}}};
    const Outcome o = gyrocal(daemon, {"pause", "s-1", "--immediate", "--operator", "Bo"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("forbidden"));
    EXPECT_THAT(o.err, HasSubstr("session s-1 belongs to operator Ana"));
    EXPECT_TRUE(o.out.empty());
    EXPECT_EQ(daemon.requests().at(0), (Json{{"id", 1},
                                             {"verb", "pause"},
                                             {"session", "s-1"},
                                             {"immediate", true},
                                             {"operator", "Bo"}}));
}

TEST(ClientCommands, EveryRefusalCodeExitsOne) {
    for (const char* code : {"busy", "not_found", "invalid_state", "forbidden", "internal"}) {
        FakeDaemon daemon{{Exchange{"abort", {test::error_reply(code, "no")}}}};
        EXPECT_EQ(gyrocal(daemon, {"abort", "s-1", "--operator", "o"}).code, kExitFailure) << code;
    }
}

TEST(ClientCommands, BadRequestReplyExitsTwo) {
    FakeDaemon daemon{{Exchange{
        "start", {test::error_reply("bad_request", "p.yaml:4:41: steps[0].run[0].move_to.rate")}}}};
    const Outcome o =
        gyrocal(daemon, {"start", "--station", "sim", "--procedure", "p.yaml", "--instrument-model",
                         "m", "--instrument-serial", "n", "--operator", "o"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("p.yaml:4:41:"));
    EXPECT_TRUE(o.out.empty());
}

TEST(ClientCommands, ConfirmSendsThePromptAndPrintsTheState) {
    FakeDaemon daemon{
        {Exchange{"confirm", {test::ok({{"session", "s-1"}, {"state", "running"}})}}}};
    const Outcome o = gyrocal(daemon, {"confirm", "s-1", "--prompt", "p1", "--operator", "Ana"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, "session s-1: confirmed: the session goes on (state running)\n");
    EXPECT_EQ(daemon.requests().at(0), (Json{{"id", 1},
                                             {"verb", "confirm"},
                                             {"session", "s-1"},
                                             {"prompt_id", "p1"},
                                             {"operator", "Ana"}}));
}

TEST(ClientCommands, DeferredPauseSaysSo) {
    FakeDaemon daemon{{Exchange{
        "pause", {test::ok({{"session", "s-1"}, {"state", "running"}, {"deferred", true}})}}}};
    const Outcome o = gyrocal(daemon, {"pause", "s-1", "--operator", "Ana"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("next run boundary"));
}

// Issue 14.10: the daemon acts for the session's operator only, so the CLI asks for the name.
TEST(ClientCommands, ControlVerbsWithoutOperatorAreUsageErrors) {
    for (const char* verb : {"pause", "resume", "abort", "confirm"}) {
        FakeDaemon daemon{{}};
        const Outcome o = gyrocal(daemon, {verb, "s-1"});
        EXPECT_EQ(o.code, kExitBadInput) << verb;
        EXPECT_THAT(o.err, HasSubstr("gyrocal " + std::string{verb} + ": --operator is required"))
            << verb;
        EXPECT_TRUE(daemon.requests().empty()) << verb;
    }
}

// --- reaching the daemon ------------------------------------------------------------------------

TEST(ClientCommands, NoDaemonExitsThreeNamingTheSocket) {
    test::TempDir dir;
    const std::string path = (dir.path() / "nobody.sock").string();
    std::ostringstream out;
    std::ostringstream err;
    const std::vector<std::string> args{"--socket", path, "status"};
    EXPECT_EQ(run(args, out, err), kExitUnreachable);
    EXPECT_THAT(err.str(), HasSubstr(path));
    EXPECT_THAT(err.str(), HasSubstr("systemctl status gyrocald"));
}

TEST(ClientCommands, WrongProtocolMajorIsRefusedBeforeAnyRequest) {
    FakeDaemon daemon{{},
                      R"({"class":"VERSION","release":"2.0.0","proto_major":2,"proto_minor":0})"
                      "\n"};
    const Outcome o = gyrocal(daemon, {"list"});
    EXPECT_EQ(o.code, kExitUnreachable);
    EXPECT_THAT(o.err, HasSubstr("control protocol 2.0"));
    EXPECT_THAT(o.err, HasSubstr("refusing"));
    EXPECT_TRUE(daemon.requests().empty());
}

TEST(ClientCommands, SilentDaemonFailsInsteadOfHanging) {
    FakeDaemon daemon{{Exchange{"list", {}}}};
    const Outcome o = gyrocal(daemon, {"list"}, "0.2");
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("no reply"));
}

TEST(ClientCommands, SocketDefaultsToTheEnvironment) {
    const char* before = std::getenv("GYROCAL_SOCKET");
    const std::optional<std::string> saved =
        before != nullptr ? std::optional<std::string>{before} : std::nullopt;
    ::setenv("GYROCAL_SOCKET", "/tmp/elsewhere.sock", 1);
    EXPECT_EQ(default_socket_path(), "/tmp/elsewhere.sock");
    ::unsetenv("GYROCAL_SOCKET");
    EXPECT_EQ(default_socket_path(), "/run/gyrocald/gyrocald.sock");
    if (saved) {
        ::setenv("GYROCAL_SOCKET", saved->c_str(), 1);
    }
}

// --- watch ------------------------------------------------------------------------------------

TEST(ClientCommands, WatchDrawsProgressUntilFinishedAndExitsZero) {
    FakeDaemon daemon{{
        Exchange{"status", {test::ok(running_status())}},
        Exchange{"subscribe", {test::ok({{"subscribed", "s-1"}}), progress(10.0)}},
        Exchange{"status",
                 {test::ok(running_status()), progress(50.2), progress(50.7),
                  test::event("s-2", "finish", {{"seq", 1}, {"reason", "other session"}}),
                  test::event("s-1", "prompt", {{"seq", 7}, {"reason", "Turn the instrument"}}),
                  progress(100.0), test::event("s-1", "finish", {{"seq", 9}, {"reason", ""}})}},
    }};
    const Outcome o = gyrocal(daemon, {"watch", "s-1"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, "session s-1: finished\n");
    // Not a terminal: one line per whole percent. 10% of a 30-wide bar is 3 marks, 50% is 15.
    EXPECT_THAT(o.err, HasSubstr("[###...........................]  10%  run 1/4  readings 1/8  "
                                 "ETA 0:10:00  dwell 10 s\n"));
    EXPECT_EQ(count(o.err, "[###############...............]  50%"), 1U);  // 50.2 and 50.7
    EXPECT_THAT(o.err, HasSubstr("] 100%"));
    EXPECT_THAT(o.err, HasSubstr("prompt: Turn the instrument\n"));
    EXPECT_THAT(o.err, HasSubstr("confirm with: gyrocal confirm s-1"));
    EXPECT_THAT(o.err, Not(HasSubstr("\r")));
    ASSERT_EQ(daemon.requests().size(), 3U);
    EXPECT_EQ(daemon.requests()[1], (Json{{"id", 2}, {"verb", "subscribe"}, {"session", "s-1"}}));
    EXPECT_TRUE(daemon.problems().empty());
}

TEST(ClientCommands, WatchEndingAbortedExitsOne) {
    FakeDaemon daemon{{
        Exchange{"status", {test::ok(running_status())}},
        Exchange{"subscribe", {test::ok({{"subscribed", "s-1"}})}},
        Exchange{"status",
                 {test::ok(running_status()), progress(20.0),
                  test::event("s-1", "suspend", {{"seq", 4}, {"reason", "temperature 24.1 C"}}),
                  test::event("s-1", "abort", {{"seq", 5}, {"reason", "operator abort"}})}},
    }};
    const Outcome o = gyrocal(daemon, {"watch", "s-1"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_EQ(o.out, "session s-1: aborted (operator abort)\n");
    EXPECT_THAT(o.err, HasSubstr("suspended: temperature 24.1 C\n"));
}

TEST(ClientCommands, WatchEndsOnABrokenStateEvent) {
    FakeDaemon daemon{{
        Exchange{"status", {test::ok(running_status())}},
        Exchange{"subscribe", {test::ok({{"subscribed", "s-1"}})}},
        Exchange{"status",
                 {test::ok(running_status()),
                  test::event("s-1", "state", {{"state", "broken"}, {"reason", "link lost"}})}},
    }};
    const Outcome o = gyrocal(daemon, {"watch", "s-1"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_EQ(o.out, "session s-1: broken (link lost)\n");
}

TEST(ClientCommands, WatchOfAFinishedSessionExitsAtOnce) {
    FakeDaemon daemon{{Exchange{"status", {test::ok(running_status("finished"))}}}};
    const Outcome o = gyrocal(daemon, {"watch", "s-1"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, "session s-1: finished\n");
    EXPECT_EQ(daemon.requests().size(), 1U);  // never subscribed
}

TEST(ClientCommands, WatchSeesAnEndBetweenStatusAndSubscribe) {
    // Running at the first status, finished by the time the subscription is in place.
    FakeDaemon daemon{{
        Exchange{"status", {test::ok(running_status())}},
        Exchange{"subscribe", {test::ok({{"subscribed", "s-1"}})}},
        Exchange{"status", {test::ok(running_status("aborted"))}},
    }};
    const Outcome o = gyrocal(daemon, {"watch", "s-1"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_EQ(o.out, "session s-1: aborted\n");
}

// --- export, certificate ----------------------------------------------------------------------

// 35 bytes with every kind of byte a PDF has (binary comment, NUL, high bytes), and their
// base64 computed outside this code (Python's base64.b64encode).
const std::string kPdf{"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n\x00\x01\x02\xfd\xfe\xff binary\n%%EOF\n", 35};
const std::string kPdfBase64 = "JVBERi0xLjQKJeLjz9MKAAEC/f7/IGJpbmFyeQolJUVPRgo=";
const std::string kRawCsv = "index,run_key,item,t_s,gyro_deg,table_deg\n0,7.4/a,1,0.5,30.001,30\n";

Json shown(const std::string& state) {
    return Json{{"session", {{"id", "s-1"}, {"state", state}}},
                {"events", Json::array()},
                {"runs", {{"committed", 1}, {"total", 4}}},
                {"readings", 1}};
}

TEST(ClientCommands, ExportWritesTheFourFiles) {
    const std::string xml = "<?xml version=\"1.0\"?><dcc:digitalCalibrationCertificate/>\n";
    FakeDaemon daemon{{
        Exchange{"show", {test::ok(shown("finished"))}},
        Exchange{"results",
                 {test::ok({{"session", "s-1"},
                            {"results", {{"K", 1.5}, {"flags", Json::array()}}},
                            {"raw_csv", kRawCsv}})}},
        Exchange{"certificate",
                 {test::ok({{"session", "s-1"},
                            {"issued", true},
                            {"number", "GC-2026-0001"},
                            {"pdf_base64", kPdfBase64}})}},
        Exchange{
            "certificate",
            {test::ok(
                {{"session", "s-1"}, {"issued", true}, {"number", "GC-2026-0001"}, {"xml", xml}})}},
    }};
    test::TempDir dir;
    const auto out = dir.path() / "export";
    const Outcome o = gyrocal(daemon, {"export", "s-1", "--out", out.string()});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(slurp(out / "raw.csv"), kRawCsv);
    EXPECT_EQ(slurp(out / "results.json"), "{\n  \"K\": 1.5,\n  \"flags\": []\n}\n");
    EXPECT_EQ(slurp(out / "certificate.pdf"), kPdf);
    EXPECT_EQ(slurp(out / "certificate.xml"), xml);
    EXPECT_THAT(o.out, HasSubstr("certificate GC-2026-0001"));
    // Nothing but the four files: no temporary left behind.
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(out)) {
        ++files;
    }
    EXPECT_EQ(files, 4U);
    EXPECT_TRUE(daemon.problems().empty());
}

TEST(ClientCommands, ExportOfAnUnfinishedSessionWritesRawCsvOnlyAndExitsOne) {
    FakeDaemon daemon{{
        Exchange{"show", {test::ok(shown("running"))}},
        Exchange{"results",
                 {test::ok({{"session", "s-1"}, {"results", nullptr}, {"raw_csv", kRawCsv}})}},
    }};
    test::TempDir dir;
    const Outcome o = gyrocal(daemon, {"export", "s-1", "--out", dir.path().string()});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("session s-1 is still running"));
    EXPECT_EQ(slurp(dir.path() / "raw.csv"), kRawCsv);
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "results.json"));
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "certificate.pdf"));
    EXPECT_EQ(daemon.requests().size(), 2U);  // no certificate asked for
}

TEST(ClientCommands, CertificateWritesTheDecodedPdf) {
    FakeDaemon daemon{
        {Exchange{"certificate", {test::ok({{"session", "s-1"}, {"pdf_base64", kPdfBase64}})}}}};
    test::TempDir dir;
    const auto file = dir.path() / "s-1.pdf";
    const Outcome o = gyrocal(daemon, {"certificate", "s-1", "--out", file.string()});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(slurp(file), kPdf);
}

TEST(ClientCommands, CertificateOfAnUnfinishedSessionIsNotFound) {
    FakeDaemon daemon{{Exchange{
        "certificate", {test::error_reply("not_found", "session s-1 has no certificate yet")}}}};
    test::TempDir dir;
    const auto file = dir.path() / "s-1.pdf";
    const Outcome o = gyrocal(daemon, {"certificate", "s-1", "--out", file.string()});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("no certificate yet"));
    EXPECT_FALSE(std::filesystem::exists(file));
}

// docs/console.md "Tokens": the token alone on stdout, the warning that it is shown once on stderr.
TEST(ClientCommands, TokenCreatePrintsTheTokenAloneAndSendsItsFields) {
    const std::string token = "gct_0000abcd_" + std::string(43, 'A');
    FakeDaemon daemon{{Exchange{"token_create",
                                {test::ok({{"token", token},
                                           {"name", "wall"},
                                           {"scope", "control"},
                                           {"operator", "Li Wei"},
                                           {"created_at", "2026-01-05T10:00:00Z"}})}}}};
    const Outcome o = gyrocal(daemon, {"token", "create", "--name", "wall", "--scope", "control",
                                       "--operator", "Li Wei"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_EQ(o.out, token + "\n");
    EXPECT_THAT(o.err, HasSubstr("shown once"));
    EXPECT_THAT(o.err, Not(HasSubstr(token)));
    ASSERT_EQ(daemon.requests().size(), 1U);
    EXPECT_EQ(daemon.requests()[0], (Json{{"id", 1},
                                          {"verb", "token_create"},
                                          {"name", "wall"},
                                          {"scope", "control"},
                                          {"operator", "Li Wei"}}));
}

TEST(ClientCommands, TokenCreateUsageErrorsNameTheCommandAndSendNothing) {
    FakeDaemon daemon{{}};
    Outcome o = gyrocal(daemon, {"token", "create", "--name", "wall"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("gyrocal token create: --scope is required"));
    o = gyrocal(daemon, {"token", "create", "--name", "wall", "--scope", "root"});
    EXPECT_EQ(o.code, kExitBadInput);
    o = gyrocal(daemon, {"token"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("gyrocal token:"));
    EXPECT_EQ(daemon.connections(), 0);
}

TEST(ClientCommands, TokenListAndRevoke) {
    FakeDaemon daemon{
        {Exchange{
             "token_list",
             {test::ok({{"tokens", Json::array({Json{{"id", "1a2b3c4d"},
                                                     {"name", "wall"},
                                                     {"scope", "view"},
                                                     {"operator", "wall"},
                                                     {"created_at", "2026-01-05T10:00:00Z"}}})}})}},
         Exchange{"token_list", {test::ok({{"tokens", Json::array()}})}},
         Exchange{"token_revoke", {test::ok({{"name", "wall"}})}},
         Exchange{"token_revoke", {test::error_reply("not_found", "no token named 'x'")}}}};
    Outcome o = gyrocal(daemon, {"token", "list"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("wall"));
    EXPECT_THAT(o.out, HasSubstr("id 1a2b3c4d"));
    EXPECT_THAT(o.out, HasSubstr("created 2026-01-05T10:00:00Z"));
    o = gyrocal(daemon, {"token", "list"});
    EXPECT_EQ(o.out, "no tokens\n");
    o = gyrocal(daemon, {"token", "revoke", "wall"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("'wall' revoked"));
    o = gyrocal(daemon, {"token", "revoke", "x"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("not_found"));
    ASSERT_EQ(daemon.requests().size(), 4U);
    EXPECT_EQ(daemon.requests()[2], (Json{{"id", 1}, {"verb", "token_revoke"}, {"name", "wall"}}));
}

}  // namespace
}  // namespace gyrocal::cli
