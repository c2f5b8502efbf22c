// The /metrics page (docs/console.md "Metrics"): a small input's page to the byte (every figure
// worked out by hand beside it), promtool's check of a rich one, and any JSON taken without a
// throw.

#include "gyrocal/metrics/metrics.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "temp_file.hpp"

namespace gyrocal::metrics {
namespace {

using namespace std::chrono_literals;

// One live session on "sim" with one device, three sessions in the journal (one in a state
// this program does not know), two stations, two commits.
MetricsInput small_input() {
    MetricsInput in;
    in.version = "0.3.0";
    in.start_time_s = 1767607200.0;  // 2026-01-05T10:00:00Z
    in.live_sessions = Json::parse(R"([{
        "id": "s1", "station": "sim", "procedure": "clause7/k.yaml", "state": "running",
        "reason": "", "operator": "Li Wei", "instrument": {"model": "GX-2", "serial": "SN 0042"},
        "unattended": false, "step": "K 1/4", "run": {"index": 1, "key": "K-2", "count": 4},
        "progress_pct": 37.5, "eta_s": 1200, "elapsed_s": 720.5,
        "readings": {"committed": 15, "total": 40}, "last_readings": [], "suspenders": [],
        "prompt": null, "pause_requested": false,
        "devices": [{"role": "turntable", "device": "sim-table", "state": "active",
                     "requests": 120, "errors": 1, "timeouts": 2, "retries": 3, "reconnects": 1,
                     "frames_lost": 0, "frames_duplicate": 0, "frames_late": 0, "garbage": 4,
                     "bad_checksums": 5, "last_latency_ms": 2.5, "max_latency_ms": 40,
                     "last_error": "timeout"}],
        "environment": {"temperature_c": 20.25, "humidity_pct": 45.5, "t_s": 700}}])");
    in.sessions =
        Json::parse(R"([{"id": "a", "state": "finished"}, {"id": "s1", "state": "running"},
        {"id": "c", "state": "finished"}, {"id": "d", "state": "zombie"}])");
    in.stations = Json::parse(R"([{"name": "sim", "online": true, "session": "s1"},
        {"name": "bench 2", "online": false, "reason": "no answer", "session": null}])");
    journal::LatencyHistogram h;
    h.observe(200us);  // le 0.0005
    h.observe(30ms);   // (0.025, 0.05]
    in.commit_latency = h.snapshot();
    return in;
}

TEST(RenderMetrics, WritesTheSmallInputsPageExactly) {
    // sessions: finished a, c → 2; running s1 → 1; zombie d → 1 after the known states; 0 else.
    // progress 37.5 % → 0.375; latencies 2.5 ms → 0.0025 s, 40 ms → 0.04 s.
    // Commits: 0.0002 → 1 at every le from 0.0005; 0.03 joins from le 0.05: 2; sum 0.0302.
    const std::string expected =
        R"txt(# HELP gyrocal_build_info Always 1; the daemon's release in its label.
# TYPE gyrocal_build_info gauge
gyrocal_build_info{version="0.3.0"} 1
# HELP gyrocal_start_time_seconds When the daemon started, Unix time in seconds.
# TYPE gyrocal_start_time_seconds gauge
gyrocal_start_time_seconds 1767607200
# HELP gyrocal_sessions Sessions in the journal, by state (every state shown, 0 included).
# TYPE gyrocal_sessions gauge
gyrocal_sessions{state="created"} 0
gyrocal_sessions{state="running"} 1
gyrocal_sessions{state="paused"} 0
gyrocal_sessions{state="suspended"} 0
gyrocal_sessions{state="finished"} 2
gyrocal_sessions{state="aborted"} 0
gyrocal_sessions{state="broken"} 0
gyrocal_sessions{state="zombie"} 1
# HELP gyrocal_station_online 1 when the station's devices answered when the daemon last connected them, else 0.
# TYPE gyrocal_station_online gauge
gyrocal_station_online{station="sim"} 1
gyrocal_station_online{station="bench 2"} 0
# HELP gyrocal_session_state 1 for the live session's current state, 0 for every other state.
# TYPE gyrocal_session_state gauge
gyrocal_session_state{session="s1",station="sim",state="created"} 0
gyrocal_session_state{session="s1",station="sim",state="running"} 1
gyrocal_session_state{session="s1",station="sim",state="paused"} 0
gyrocal_session_state{session="s1",station="sim",state="suspended"} 0
gyrocal_session_state{session="s1",station="sim",state="finished"} 0
gyrocal_session_state{session="s1",station="sim",state="aborted"} 0
gyrocal_session_state{session="s1",station="sim",state="broken"} 0
gyrocal_session_state{session="s1",station="sim",state="waiting"} 0
# HELP gyrocal_session_info Always 1; a live session's procedure, operator and instrument in its labels.
# TYPE gyrocal_session_info gauge
gyrocal_session_info{session="s1",station="sim",procedure="clause7/k.yaml",operator="Li Wei",instrument_model="GX-2",instrument_serial="SN 0042"} 1
# HELP gyrocal_session_progress_ratio Fraction of the session's readings done, 0 to 1 (STATUS progress_pct / 100).
# TYPE gyrocal_session_progress_ratio gauge
gyrocal_session_progress_ratio{session="s1",station="sim"} 0.375
# HELP gyrocal_session_readings_committed Readings committed to the journal (a run redone on resume drops its own).
# TYPE gyrocal_session_readings_committed gauge
gyrocal_session_readings_committed{session="s1",station="sim"} 15
# HELP gyrocal_session_readings_planned Readings the session's plan takes.
# TYPE gyrocal_session_readings_planned gauge
gyrocal_session_readings_planned{session="s1",station="sim"} 40
# HELP gyrocal_session_runs_planned Runs in the session's plan.
# TYPE gyrocal_session_runs_planned gauge
gyrocal_session_runs_planned{session="s1",station="sim"} 4
# HELP gyrocal_session_eta_seconds Estimated station time left until the session's last reading, in seconds.
# TYPE gyrocal_session_eta_seconds gauge
gyrocal_session_eta_seconds{session="s1",station="sim"} 1200
# HELP gyrocal_session_elapsed_seconds Station time the session has run, in seconds.
# TYPE gyrocal_session_elapsed_seconds gauge
gyrocal_session_elapsed_seconds{session="s1",station="sim"} 720.5
# HELP gyrocal_session_suspended 1 while a suspender holds the session (state suspended), else 0.
# TYPE gyrocal_session_suspended gauge
gyrocal_session_suspended{session="s1",station="sim"} 0
# HELP gyrocal_session_suspender_active 1 for each condition that holds the live session suspended (clause 6.2).
# TYPE gyrocal_session_suspender_active gauge
# HELP gyrocal_session_prompt_pending 1 while the session waits for an operator's confirm, else 0.
# TYPE gyrocal_session_prompt_pending gauge
gyrocal_session_prompt_pending{session="s1",station="sim"} 0
# HELP gyrocal_device_link_up 1 while the device's link is open (state connected or active), else 0.
# TYPE gyrocal_device_link_up gauge
gyrocal_device_link_up{session="s1",station="sim",role="turntable",device="sim-table"} 1
# HELP gyrocal_device_requests_total Operations asked of the device. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_requests_total counter
gyrocal_device_requests_total{session="s1",station="sim",role="turntable",device="sim-table"} 120
# HELP gyrocal_device_errors_total Operations that failed after the retries. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_errors_total counter
gyrocal_device_errors_total{session="s1",station="sim",role="turntable",device="sim-table"} 1
# HELP gyrocal_device_timeouts_total Requests that got no answer in time. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_timeouts_total counter
gyrocal_device_timeouts_total{session="s1",station="sim",role="turntable",device="sim-table"} 2
# HELP gyrocal_device_retries_total Requests sent again. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_retries_total counter
gyrocal_device_retries_total{session="s1",station="sim",role="turntable",device="sim-table"} 3
# HELP gyrocal_device_reconnects_total Links closed and opened again. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_reconnects_total counter
gyrocal_device_reconnects_total{session="s1",station="sim",role="turntable",device="sim-table"} 1
# HELP gyrocal_device_frames_lost_total Gyro frames missing from the sequence numbers. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_frames_lost_total counter
gyrocal_device_frames_lost_total{session="s1",station="sim",role="turntable",device="sim-table"} 0
# HELP gyrocal_device_frames_duplicate_total Gyro frames received twice. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_frames_duplicate_total counter
gyrocal_device_frames_duplicate_total{session="s1",station="sim",role="turntable",device="sim-table"} 0
# HELP gyrocal_device_frames_late_total Gyro frames that came out of order. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_frames_late_total counter
gyrocal_device_frames_late_total{session="s1",station="sim",role="turntable",device="sim-table"} 0
# HELP gyrocal_device_garbage_total Bytes or frames that framed as nothing. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_garbage_total counter
gyrocal_device_garbage_total{session="s1",station="sim",role="turntable",device="sim-table"} 4
# HELP gyrocal_device_bad_checksums_total Frames whose checksum was wrong. Counts from when the daemon made the device; a device made again starts at 0.
# TYPE gyrocal_device_bad_checksums_total counter
gyrocal_device_bad_checksums_total{session="s1",station="sim",role="turntable",device="sim-table"} 5
# HELP gyrocal_device_last_latency_seconds The device's last answer's latency, in seconds.
# TYPE gyrocal_device_last_latency_seconds gauge
gyrocal_device_last_latency_seconds{session="s1",station="sim",role="turntable",device="sim-table"} 0.0025
# HELP gyrocal_device_max_latency_seconds The device's longest answer latency so far, in seconds.
# TYPE gyrocal_device_max_latency_seconds gauge
gyrocal_device_max_latency_seconds{session="s1",station="sim",role="turntable",device="sim-table"} 0.04
# HELP gyrocal_laboratory_temperature_celsius The laboratory's temperature at the station's last reading, in degrees Celsius.
# TYPE gyrocal_laboratory_temperature_celsius gauge
gyrocal_laboratory_temperature_celsius{station="sim"} 20.25
# HELP gyrocal_laboratory_relative_humidity_percent The laboratory's relative humidity at the station's last reading, in percent (0 to 100).
# TYPE gyrocal_laboratory_relative_humidity_percent gauge
gyrocal_laboratory_relative_humidity_percent{station="sim"} 45.5
# HELP gyrocal_laboratory_reading_time_seconds Station time of the laboratory's last reading, in seconds of the session's clock.
# TYPE gyrocal_laboratory_reading_time_seconds gauge
gyrocal_laboratory_reading_time_seconds{station="sim"} 700
# HELP gyrocal_journal_commit_duration_seconds Time of each write transaction the journal committed (BEGIN IMMEDIATE to COMMIT synced), in seconds, since the daemon started.
# TYPE gyrocal_journal_commit_duration_seconds histogram
gyrocal_journal_commit_duration_seconds_bucket{le="0.0005"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.001"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.0025"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.005"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.01"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.025"} 1
gyrocal_journal_commit_duration_seconds_bucket{le="0.05"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="0.1"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="0.25"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="0.5"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="1"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="2.5"} 2
gyrocal_journal_commit_duration_seconds_bucket{le="+Inf"} 2
gyrocal_journal_commit_duration_seconds_sum 0.0302
gyrocal_journal_commit_duration_seconds_count 2
)txt";
    EXPECT_EQ(render_metrics(small_input()), expected);
}

// Two live sessions with names that need every escape, Chinese text, a suspended session
// with two suspenders and a prompt, a faulted device, a NaN, an unknown environment.
MetricsInput rich_input() {
    MetricsInput in = small_input();
    Json second = Json::parse(R"({
        "id": "s2", "station": "台架 \"B\"\\2\nnew line", "procedure": "校准/全部.yaml",
        "state": "suspended", "operator": "王\\芳 \"Fang\"",
        "instrument": {"model": "光纤陀螺 GX-9", "serial": "SN\n\"7\""},
        "run": {"index": null, "key": null, "count": 12}, "progress_pct": 0, "eta_s": 86400,
        "elapsed_s": null, "readings": {"committed": 0, "total": null},
        "suspenders": [{"condition": "temperature", "reason": "21.3 °C > 21", "since_s": 30},
                       {"condition": "humidity", "reason": "80 % > 75", "since_s": 31}],
        "prompt": {"id": "p1", "text": "Mount the gyro \"upright\""},
        "devices": [{"role": "gyro", "device": "daq\\can0", "state": "fault", "requests": 7,
                     "errors": 7, "timeouts": 7, "retries": 21, "reconnects": 3,
                     "frames_lost": 1000000000000, "frames_duplicate": 2, "frames_late": 1,
                     "garbage": 0, "bad_checksums": 0, "last_latency_ms": 0,
                     "max_latency_ms": 1500, "last_error": "no answer\nat all"},
                    {"role": "environment", "device": "环境", "state": "connected",
                     "requests": 1, "errors": 0, "timeouts": 0, "retries": 0, "reconnects": 0,
                     "frames_lost": 0, "frames_duplicate": 0, "frames_late": 0, "garbage": 0,
                     "bad_checksums": 0, "last_latency_ms": 3, "max_latency_ms": 3,
                     "last_error": ""}],
        "environment": null})");
    second["devices"][1]["last_latency_ms"] = std::numeric_limits<double>::quiet_NaN();
    in.live_sessions.push_back(second);
    in.sessions.push_back({{"id", "s2"}, {"state", "suspended"}});
    in.stations.push_back({{"name", "台架 \"B\"\\2\nnew line"}, {"online", true}});
    journal::LatencyHistogram h;
    for (const auto d : {100us, 900us, 4000us, 4000us, 70000us, 600000us, 2600000us}) {
        h.observe(d);
    }
    in.commit_latency = h.snapshot();
    return in;
}

// Runs /usr/bin/promtool check metrics on `page`; its exit status and everything it printed.
struct Check {
    int status = -1;
    std::string output;
};
Check promtool_check(const std::string& page) {
    test::TempDir dir;
    const auto in = dir.write("metrics.txt", page);
    const auto out = dir.path() / "promtool.out";
    const std::string command =
        "/usr/bin/promtool check metrics < '" + in.string() + "' > '" + out.string() + "' 2>&1";
    const int raw = std::system(command.c_str());
    Check c;
    c.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    std::ifstream f(out);
    std::ostringstream text;
    text << f.rdbuf();
    c.output = text.str();
    return c;
}

TEST(RenderMetrics, PassesPromtoolsCheckAndLintOnARichInput) {
    if (!std::filesystem::exists("/usr/bin/promtool")) {
        GTEST_SKIP() << "no /usr/bin/promtool (Debian package prometheus)";
    }
    const std::string page = render_metrics(rich_input());
    // The odd names arrive escaped: "台架 \"B\"\\2\nnew line" keeps its Chinese and escapes
    // the quotes, the backslash and the newline.
    EXPECT_NE(page.find("gyrocal_station_online{station=\"台架 \\\"B\\\"\\\\2\\nnew line\"} 1\n"),
              std::string::npos);
    EXPECT_NE(page.find("gyrocal_device_frames_lost_total{session=\"s2\",station=\"台架 "
                        "\\\"B\\\"\\\\2\\nnew line\",role=\"gyro\",device=\"daq\\\\can0\"} "
                        "1000000000000\n"),
              std::string::npos);
    // Suspended, two suspenders, the prompt pending, the faulted gyro's link down.
    EXPECT_NE(page.find("gyrocal_sessions{state=\"suspended\"} 1\n"), std::string::npos);
    EXPECT_NE(page.find("condition=\"humidity\"} 1\n"), std::string::npos);
    EXPECT_NE(page.find("gyrocal_device_link_up{session=\"s2\",station=\"台架 \\\"B\\\"\\\\2\\nnew "
                        "line\",role=\"gyro\",device=\"daq\\\\can0\"} 0\n"),
              std::string::npos);
    // NaN as the format spells it; 1500 ms is 1.5 s.
    EXPECT_NE(page.find("role=\"environment\",device=\"环境\"} NaN\n"), std::string::npos);
    EXPECT_NE(page.find("device=\"daq\\\\can0\"} 1.5\n"), std::string::npos);
    // Commits: 0.0001 0.0009 0.004 0.004 0.07 0.6 2.6 → le 0.001: 2, le 0.005: 4, le 0.1: 5,
    // le 1: 6, +Inf: 7; sum 0.0001 + 0.0009 + 0.008 + 0.07 + 0.6 + 2.6 = 3.279.
    EXPECT_NE(page.find("_bucket{le=\"0.001\"} 2\n"), std::string::npos);
    EXPECT_NE(page.find("_bucket{le=\"0.005\"} 4\n"), std::string::npos);
    EXPECT_NE(page.find("_bucket{le=\"0.1\"} 5\n"), std::string::npos);
    EXPECT_NE(page.find("_bucket{le=\"1\"} 6\n"), std::string::npos);
    EXPECT_NE(page.find("_bucket{le=\"+Inf\"} 7\n"), std::string::npos);
    EXPECT_NE(page.find("_sum 3.279\n"), std::string::npos);

    const Check c = promtool_check(page);
    EXPECT_EQ(c.status, 0) << c.output << "\n--- page ---\n" << page;
    EXPECT_EQ(c.output, "") << page;
}

TEST(RenderMetrics, PromtoolSeesABrokenPage) {
    // The check above means something only if promtool refuses what is wrong: an unescaped
    // quote in a label value, and a counter without _total (lint).
    if (!std::filesystem::exists("/usr/bin/promtool")) {
        GTEST_SKIP() << "no /usr/bin/promtool (Debian package prometheus)";
    }
    EXPECT_NE(promtool_check("# HELP gyrocal_x x\n# TYPE gyrocal_x gauge\ngyrocal_x{a=\"\"\"} 1\n")
                  .status,
              0);
    const Check lint =
        promtool_check("# HELP gyrocal_x x\n# TYPE gyrocal_x counter\ngyrocal_x 1\n");
    EXPECT_NE(lint.status, 0);
    EXPECT_NE(lint.output.find("_total"), std::string::npos) << lint.output;
}

// Issue 24.3: a session at a prompt is `waiting` (a live state the journal does not keep), and
// the gauge says so rather than `running`.
TEST(RenderMetrics, ASessionAtAPromptIsWaitingInTheStateGauge) {
    MetricsInput in = small_input();
    in.live_sessions[0]["state"] = "waiting";
    const std::string page = render_metrics(in);
    EXPECT_NE(
        page.find("gyrocal_session_state{session=\"s1\",station=\"sim\",state=\"waiting\"} 1\n"),
        std::string::npos);
    EXPECT_NE(
        page.find("gyrocal_session_state{session=\"s1\",station=\"sim\",state=\"running\"} 0\n"),
        std::string::npos);
}

TEST(RenderMetrics, TakesAnyJsonWithoutThrowing) {
    MetricsInput in;
    in.live_sessions = Json::parse(R"([1, null, "s", {"station": "no id"},
        {"id": 5}, {"id": "x", "devices": {"not": "an array"}, "progress_pct": "half",
         "readings": [], "suspenders": 3, "prompt": false, "environment": []},
        {"id": "y", "station": 7, "devices": [1, {"device": "no role"},
         {"role": "gyro", "state": 1, "requests": "many", "last_latency_ms": true}]},
        {"id": "x", "state": "running"}])");
    in.sessions = Json::parse(R"({"not": "an array"})");
    in.stations = Json::parse(R"([{"name": "st"}, {"online": true}, {"name": 1, "online": 1}])");
    std::string page;
    ASSERT_NO_THROW(page = render_metrics(in));
    // Only what is well-formed shows: session y (station not a string: ""), and x: its first
    // entry has no state, so the second's state series are new, while its info series repeats
    // the first's and is skipped.
    EXPECT_NE(page.find("gyrocal_session_info{session=\"y\",station=\"\",procedure=\"\","),
              std::string::npos);
    EXPECT_NE(page.find("gyrocal_session_state{session=\"x\",station=\"\",state=\"running\"} 1\n"),
              std::string::npos);
    const auto info_x = page.find("gyrocal_session_info{session=\"x\"");
    ASSERT_NE(info_x, std::string::npos);
    EXPECT_EQ(page.find("gyrocal_session_info{session=\"x\"", info_x + 1), std::string::npos);
    EXPECT_EQ(page.find("gyrocal_device_link_up{"), std::string::npos);
    EXPECT_EQ(page.find("gyrocal_station_online{"), std::string::npos);
    EXPECT_NE(page.find("gyrocal_sessions{state=\"broken\"} 0\n"), std::string::npos);
    if (std::filesystem::exists("/usr/bin/promtool")) {
        const Check c = promtool_check(page);
        EXPECT_EQ(c.status, 0) << c.output;
        EXPECT_EQ(c.output, "");
    }
}

}  // namespace
}  // namespace gyrocal::metrics
