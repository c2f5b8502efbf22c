// `gyrocal run` on the embedded simulated station, in virtual time, end to end.

#include <arpa/inet.h>
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "gyrocal/cli/cli.hpp"
#include "temp_file.hpp"
#include "text_lines.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using json = nlohmann::json;
using test::lines_of;

const std::string kSource = GYROCAL_SOURCE_DIR;

struct Outcome {
    int code;
    std::string out;
    std::string err;
};

Outcome gyrocal(std::vector<std::string> args) {
    std::ostringstream out;
    std::ostringstream err;
    const int code = run(args, out, err);
    return {code, out.str(), err.str()};
}

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(RunCommand, Clause74OnTheSimulatedStation) {
    test::TempDir dir;
    const auto out = dir.path() / "session";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               kSource + "/procedures/clause7/position-deviation.yaml", "--out",
                               out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes",
                               "--instrument-serial", "SN-7", "--session-id", "t74"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    // 7.4: twelve runs of 0→30°…360°, one E reading each, plus the header and a comment line.
    const std::string csv = slurp(out / "raw.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 12 + 2);
    const json r = json::parse(slurp(out / "results.json"));
    ASSERT_TRUE(r["E"].is_object());
    EXPECT_EQ(r["E"]["points"].size(), 12U);
    // The injected errors at these points stay under 1.5″ (scale 0.4 ppm·360° = 0.52″,
    // rate error 0.23″ at 60 °/s over 360°, non-linearity ≤ 0.5″, positioning ≤ 0.08″, the
    // tilt-coupled Earth rate and noise ≈ 0.1″).
    EXPECT_LT(r["E"]["value"].get<double>(), 1.5);
    EXPECT_TRUE(r["R"].is_null());  // one repeat
    EXPECT_EQ(r["session"]["id"], "t74");
    EXPECT_EQ(r["session"]["instrument"]["serial"], "SN-7");
    EXPECT_EQ(r["session"]["clock"], "virtual");
    EXPECT_EQ(r["session"]["procedure"]["sha256"].get<std::string>().size(), 64U);
    EXPECT_TRUE(std::filesystem::exists(out / "certificate.pdf"));
}

// `gyrocal run` of a shipped procedure on the simulated station, then `gyrocal analyze` of its
// raw.csv: the results.json of each.
struct RunAndAnalyze {
    json from_run;
    json from_analyze;
};
RunAndAnalyze run_and_analyze(const std::string& procedure) {
    test::TempDir dir;
    const auto out = dir.path() / "s";
    RunAndAnalyze r;
    const Outcome run = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                                 kSource + "/procedures/clause7/" + procedure, "--out",
                                 out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
    EXPECT_EQ(run.code, kExitOk) << run.err;
    const Outcome a = gyrocal({"analyze", (out / "raw.csv").string(), "--station",
                               kSource + "/config/sim.yaml", "--json"});
    EXPECT_EQ(a.code, kExitOk) << a.err;
    if (run.code == kExitOk && a.code == kExitOk) {
        r.from_run = json::parse(slurp(out / "results.json"));
        r.from_analyze = json::parse(a.out);
    }
    return r;
}

TEST(RunCommand, AnalyzeOfTheRawDataReproducesTheResults) {
    const auto [from_run, from_analyze] = run_and_analyze("k-scale-factor.yaml");
    ASSERT_FALSE(from_run.is_null());
    EXPECT_EQ(from_run["K"]["value"], from_analyze["K"]["value"]);
    EXPECT_EQ(from_run["K"]["Ki"], from_analyze["K"]["Ki"]);
    EXPECT_EQ(from_run["Kl"], from_analyze["Kl"]);
    // 7.1 on the sim: K_true = 2768·(1 + 0.4e-6) = 2768.0011 counts/°; the periodic
    // non-linearity (0.5″) adds at most 0.5/3600/60 = 2.3e-6 relative (0.0064 counts/°) at 60°.
    EXPECT_NEAR(from_run["K"]["value"].get<double>(), 2768.0011, 0.01);
    EXPECT_TRUE(from_run["K"]["earth_rate_corrected"].get<bool>());
}

TEST(RunCommand, AnalyzeOfTheFullCampaignsRawDataRaisesTheSameFlags) {
    // Issue 11.4: the runner times a reading at the mean of its latch times and flags it past
    // Appendix A's 0.5 min; `gyrocal analyze` must raise exactly those flags from raw.csv's
    // t_s, on every sequence (the 1 and 10 °/s ones are the late ones), not only on 7.4's.
    const auto [from_run, from_analyze] = run_and_analyze("full.yaml");
    ASSERT_FALSE(from_run.is_null());
    std::size_t late = 0;
    for (const auto& f : from_run["flags"]) {
        late += f["code"] == "read_delay" ? 1U : 0U;
    }
    // 0→360° at 1 °/s alone takes 6 min: the twelve 1 °/s stops are all late, and at 10 °/s
    // 300°, 330° and 360° (30 s, 33 s, 36 s of turning, plus the settle) are.
    EXPECT_EQ(late, 15U);
    EXPECT_EQ(from_run["flags"], from_analyze["flags"]);
    // Issue 11.5: the Earth-rate compensation is recorded before 7.3 (up) and after each
    // re-pointing (north, east), apart from the flags; sim.yaml's instrument tracks it itself.
    std::vector<std::string> compensated;
    std::string bounds;
    for (const auto& r : from_run["records"]) {
        if (r["code"] == "earth_rate_compensation") {
            compensated.push_back(r["message"]);
        } else if (r["code"] == "rotation_time_bound") {
            bounds = r["message"];
        }
    }
    ASSERT_EQ(compensated.size(), 3U);
    EXPECT_NE(compensated[0].find("axis up"), std::string::npos);
    EXPECT_NE(compensated[2].find("axis east"), std::string::npos);
    // Issue 11.3, the bounds on the record: 7.4's 2 s at 60 °/s; 2 s + v/(60 °/s²) elsewhere,
    // 300 °/s: 2 + 5 = 7 s.
    EXPECT_NE(bounds.find(" 60 °/s 2 s;"), std::string::npos) << bounds;
    EXPECT_NE(bounds.find(" 300 °/s 7 s"), std::string::npos) << bounds;
    EXPECT_TRUE(from_analyze["records"].empty());
}

TEST(RunCommand, AnInvalidProcedureMovesNothingAndWritesNothing) {
    test::TempDir dir;
    const auto bad = dir.write("bad.yaml", "procedure: x\nsteps:\n  - fly: 3\n");
    const auto out = dir.path() / "never";
    const Outcome o =
        gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure", bad.string(),
                 "--out", out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("bad.yaml:3:"));
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(RunCommand, APromptWithoutAnOperatorStopsTheSession) {
    // full.yaml asks the operator to mount the instrument; without --yes and no terminal the
    // session stops at once, having taken no reading.
    test::TempDir dir;
    const auto out = dir.path() / "s";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               kSource + "/procedures/clause7/full.yaml", "--out", out.string(),
                               "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_THAT(o.err, HasSubstr("the operator did not confirm"));
    EXPECT_THAT(o.err, HasSubstr("the 0 readings taken are in"));
}

// One 7.4-style run: from 0° with both readings zeroed to `point` at 60 °/s, one E reading.
std::string e_run(const std::string& point) {
    return "  - run:\n"
           "      - move_to: { angle: 0 deg, rate: 60 deg/s }\n"
           "      - zero: [turntable, gyro]\n"
           "      - move_to: { angle: " +
           point +
           ", rate: 60 deg/s }\n"
           "      - settle: 2 s\n"
           "      - sample: { item: E, point: " +
           point + ", average: 1 s }\n";
}

// A procedure that points the axis north for one E reading at 30°, then up for one at 90°,
// analysing `items`. Cg would compare north's 30° with the up reading there, and up has none.
std::string repointing_procedure(const std::string& items) {
    return "procedure: repoint\n"
           "spec_clause: \"7.7\"\n"
           "title: E with the axis pointed north, then up\n"
           "steps:\n"
           "  - set_pointing: north\n" +
           e_run("30 deg") + "  - set_pointing: up\n" + e_run("90 deg") +
           "  - move_to: { angle: 0 deg, rate: 60 deg/s }\n"
           "analysis:\n"
           "  items: " +
           items + "\n";
}

TEST(RunCommand, AProcedureAnalysingOnlyEDoesNotFormCgAfterARepointing) {
    // Issue 10.3: with `items: [E]` the north reading feeds no listed item; formed, Cg would
    // fail (no up reading at 30°, as the next test shows).
    test::TempDir dir;
    const auto procedure = dir.write("repoint.yaml", repointing_procedure("[E]"));
    const auto out = dir.path() / "s";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               procedure.string(), "--out", out.string(), "--plugins",
                               GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
    ASSERT_EQ(o.code, kExitOk) << o.err;
    const auto csv = lines_of(slurp(out / "raw.csv"));
    ASSERT_EQ(csv.size(), 2U + 2U);  // the comment, the header, both readings
    EXPECT_THAT(csv[2], ::testing::StartsWith("E,1,60,north,30,"));
    EXPECT_THAT(csv[3], ::testing::StartsWith("E,1,60,up,90,"));
    const json r = json::parse(slurp(out / "results.json"));
    EXPECT_TRUE(r["Cg"].is_null());
    ASSERT_TRUE(r["E"].is_object());
    EXPECT_EQ(r["E"]["points"].size(), 1U);  // the up reading at 90°
    EXPECT_EQ(r["session"]["readings"], 2);
    std::string left_out;
    for (const auto& x : r["records"]) {
        if (x["code"] == "readings_not_analysed") {
            left_out = x["message"];
        }
    }
    EXPECT_THAT(left_out, ::testing::StartsWith("1 of the 2 readings feed no item the procedure "
                                                "analyses (E)"));
}

TEST(RunCommand, AnAnalysisFailureAfterMotionKeepsRawCsvAndExitsOne) {
    // Cg listed: the north reading at 30° has no up reference there (7.7 compares a pointing's
    // reading with the up one at the same point), once both readings are taken.
    test::TempDir dir;
    const auto procedure = dir.write("repoint.yaml", repointing_procedure("[E, Cg]"));
    const auto out = dir.path() / "s";
    std::filesystem::create_directories(out);
    test::TempDir earlier;  // an earlier run's results in DIR must not stay beside new readings
    std::filesystem::copy_file(earlier.write("results.json", "{}\n"), out / "results.json");
    std::filesystem::copy_file(earlier.write("certificate.pdf", "%PDF-"), out / "certificate.pdf");
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               procedure.string(), "--out", out.string(), "--plugins",
                               GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
    EXPECT_EQ(o.code, kExitFailure);
    EXPECT_EQ(o.out, "");
    // The reason at its row: the north reading is raw.csv's line 3 (after the comment and the
    // header).
    EXPECT_THAT(o.err, HasSubstr("error: raw.csv:3: point_deg: Cg (7.7): no reference reading "
                                 "(up) at point 30°\n"));
    EXPECT_THAT(o.err, HasSubstr("the analysis failed: the 2 readings taken are in " +
                                 (out / "raw.csv").string()));
    const auto csv = lines_of(slurp(out / "raw.csv"));
    ASSERT_EQ(csv.size(), 2U + 2U);
    EXPECT_THAT(csv[2], ::testing::StartsWith("E,1,60,north,30,"));
    EXPECT_THAT(csv[3], ::testing::StartsWith("E,1,60,up,90,"));
    EXPECT_FALSE(std::filesystem::exists(out / "results.json"));
    EXPECT_FALSE(std::filesystem::exists(out / "certificate.pdf"));
}

TEST(RunCommand, AnItemTheProcedureCannotFormIsBadInputBeforeAnythingMoves) {
    // Cg needs readings at another pointing than up; this procedure takes none, which the
    // compiler sees: exit 2, and DIR is never made.
    test::TempDir dir;
    const auto procedure = dir.write("up-only.yaml",
                                     "procedure: up-only\n"
                                     "spec_clause: \"7.7\"\n"
                                     "title: Cg without another pointing\n"
                                     "steps:\n" +
                                         e_run("90 deg") + "analysis:\n  items: [E, Cg]\n");
    const auto out = dir.path() / "never";
    const Outcome o = gyrocal({"run", "--station", kSource + "/config/sim.yaml", "--procedure",
                               procedure.string(), "--out", out.string(), "--plugins",
                               GYROCAL_PLUGIN_BUILD_DIR, "--yes"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_THAT(o.err, HasSubstr("up-only.yaml:12:"));
    EXPECT_THAT(o.err, HasSubstr("item Cg needs"));
    EXPECT_THAT(o.err, ::testing::Not(HasSubstr("run 1/1")));  // no progress: nothing ran
    EXPECT_FALSE(std::filesystem::exists(out));
}

// `gyrocal` as its own process, its standard error captured whole (the devices' own lines
// included, which an in-process run's `err` stream would not see).
struct Process {
    int code = -1;
    std::string err;
};
Process gyrocal_process(const std::vector<std::string>& args, const test::TempDir& dir) {
    std::string binary = GYROCAL_CLI;
    std::vector<char*> argv{binary.data()};
    std::vector<std::string> copy = args;
    for (auto& a : copy) {
        argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    const std::string err_file = (dir.path() / "stderr.txt").string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0600);
    pid_t pid = -1;
    const int spawned = posix_spawn(&pid, binary.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    Process p;
    if (spawned != 0) {
        p.err = std::string{"posix_spawn: "} + std::strerror(spawned);
        return p;
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    p.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    p.err = slurp(err_file);
    return p;
}

std::size_t lines_with(const std::string& text, const std::string& part) {
    std::size_t n = 0;
    for (const auto& line : lines_of(text)) {
        n += line.find(part) != std::string::npos ? 1U : 0U;
    }
    return n;
}

// config/sim.yaml with `from` replaced by `to`.
std::string sim_station_with(const std::string& from, const std::string& to) {
    std::string text = slurp(kSource + "/config/sim.yaml");
    const auto at = text.find(from);
    if (at == std::string::npos) {
        ADD_FAILURE() << "config/sim.yaml has no '" << from << "'";
        return text;
    }
    return text.replace(at, from.size(), to);
}

TEST(RunCommand, ADeviceFailingMidRunIsReportedOnceOnStandardError) {
    // Issue 16.5. The sim turntable's link is lost 30 s into the run: the dry run has the north
    // reading at 20 s + 4 s, then 20 s of re-pointing, so one reading is taken, then the table
    // fails. One fatal error: one line naming it.
    test::TempDir dir;
    const auto station = dir.write(
        "station.yaml", sim_station_with("\nsim:\n",
                                         "\nsim:\n  faults:\n    link_loss:\n      - { device: "
                                         "turntable, start_s: 30, duration_s: 100000 }\n"));
    const auto procedure = dir.write("repoint.yaml", repointing_procedure("[E]"));
    const auto out = dir.path() / "s";
    const Process p =
        gyrocal_process({"run", "--station", station.string(), "--procedure", procedure.string(),
                         "--out", out.string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes"},
                        dir);
    EXPECT_EQ(p.code, kExitFailure) << p.err;
    EXPECT_EQ(lines_with(p.err, "link lost"), 1U) << p.err;
    EXPECT_EQ(lines_with(p.err, "error:"), 1U) << p.err;
    EXPECT_THAT(p.err, HasSubstr("the 1 readings taken are in"));
}

TEST(RunCommand, AModbusTurntableThatCannotBeReachedIsReportedOnceOnStandardError) {
    // Issue 16.5: the Modbus link logged the failure it returned, and `gyrocal run` printed
    // it again. A socket bound but not listening refuses the connection.
    const int sock = ::socket(AF_INET, SOCK_STREAM, 0);
    ASSERT_GE(sock, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof addr;
    ASSERT_EQ(::bind(sock, reinterpret_cast<sockaddr*>(&addr), len), 0);
    ASSERT_EQ(::getsockname(sock, reinterpret_cast<sockaddr*>(&addr), &len), 0);
    const std::string port = std::to_string(ntohs(addr.sin_port));
    test::TempDir dir;
    const auto station = dir.write(
        "station.yaml",
        sim_station_with("driver: { type: sim-turntable }",
                         "driver: { type: modbus-turntable, host: 127.0.0.1, port: " + port +
                             ", register_map: " + kSource +
                             "/config/protocols/turntable-modbus.yaml }"));
    const Process p = gyrocal_process(
        {"run", "--station", station.string(), "--procedure",
         kSource + "/procedures/clause7/position-deviation.yaml", "--out",
         (dir.path() / "s").string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR, "--yes"},
        dir);
    ::close(sock);
    EXPECT_EQ(p.code, kExitFailure) << p.err;
    EXPECT_EQ(lines_with(p.err, "Connection refused"), 1U) << p.err;
    EXPECT_THAT(p.err, HasSubstr("error: io: turntable: connect: "));
    EXPECT_THAT(p.err, HasSubstr("the 0 readings taken are in"));
}

// A Modbus TCP controller on loopback that accepts every connection and closes it at once:
// each request fails as a broken link.
class HangingUpController {
  public:
    HangingUpController() {
        fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in addr{};
        addr.sin_family = AF_INET;
        addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t len = sizeof addr;
        if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), len) != 0 ||
            ::listen(fd_, 8) != 0 ||
            ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
            throw std::runtime_error(std::string{"cannot listen: "} + std::strerror(errno));
        }
        port_ = ntohs(addr.sin_port);
        thread_ = std::thread([this] {
            for (int c; (c = ::accept(fd_, nullptr, nullptr)) >= 0;) {
                ::close(c);
            }
        });
    }
    HangingUpController(const HangingUpController&) = delete;
    HangingUpController& operator=(const HangingUpController&) = delete;
    ~HangingUpController() {
        ::shutdown(fd_, SHUT_RDWR);  // ends the accept
        thread_.join();
        ::close(fd_);
    }
    std::string port() const { return std::to_string(port_); }

  private:
    int fd_ = -1;
    int port_ = 0;
    std::thread thread_;
};

TEST(RunCommand, TheDevicesLogToStderrUnderTheirRoles) {
    // The controller hangs up on every connection: the link retries the connect's first read
    // on a new connection, a failure only the driver's own line (a warning, named after the
    // device's role) tells; the second is the connect's error, which gyrocal run prints.
    const HangingUpController controller;
    test::TempDir dir;
    const auto station = dir.write(
        "station.yaml",
        sim_station_with(
            "driver: { type: sim-turntable }",
            "driver: { type: modbus-turntable, host: 127.0.0.1, port: " + controller.port() +
                ", register_map: " + kSource + "/config/protocols/turntable-modbus.yaml }"));
    const Outcome o = gyrocal({"run", "--station", station.string(), "--procedure",
                               kSource + "/procedures/clause7/position-deviation.yaml", "--out",
                               (dir.path() / "s").string(), "--plugins", GYROCAL_PLUGIN_BUILD_DIR});
    EXPECT_EQ(o.code, kExitFailure) << o.err;
    EXPECT_EQ(lines_with(o.err, "warning: turntable: tcp 127.0.0.1:" + controller.port() +
                                    " unit 1: read of "),
              1U)
        << o.err;
    EXPECT_EQ(lines_with(o.err, "error: io: turntable: connect: "), 1U) << o.err;
}

}  // namespace
}  // namespace gyrocal::cli
