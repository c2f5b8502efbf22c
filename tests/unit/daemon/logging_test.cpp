// The daemon's log: its own lines carry no name, a station's devices' lines carry theirs
// ("<station>.<role>: "), escaped like the message, through the same sink (a file here).

#include "gyrocal/daemon/logging.hpp"

#include <gtest/gtest.h>
#include <spdlog/logger.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/api/device_log.hpp"
#include "temp_file.hpp"

namespace gyrocal::daemon {
namespace {

std::vector<std::string> lines_of(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) {
        out.push_back(line);
    }
    return out;
}

// "2024-01-02T03:04:05.678 warning text": the text after the timestamp and the level.
std::string after_level(const std::string& line) {
    const auto first = line.find(' ');
    const auto second = line.find(' ', first + 1);
    return second == std::string::npos ? line : line.substr(second + 1);
}

TEST(DaemonLog, ADevicesLinesCarryItsStationAndRole) {
    test::TempDir dir;
    LogConfig config;
    config.sink = "file";
    config.file = dir.path() / "gyrocald.log";
    const auto previous = spdlog::default_logger();
    auto daemon_log = make_logger(config);
    VirtualClock clock;
    {
        auto table = drivers::make_device_logger(station_log("bay-2"), "turntable", {}, clock);
        auto odd = drivers::make_device_logger(station_log("bay\n2"), "gyro", {}, clock);
        spdlog::info("station bay-2: not available");
        table->warn("cannot open rtu /dev/ttyUSB9");
        odd->warn("frame lost");
        table->flush();
        odd->flush();
    }
    daemon_log->flush();
    spdlog::set_default_logger(previous);
    const auto lines = lines_of(config.file);
    ASSERT_EQ(lines.size(), 3U);
    EXPECT_EQ(after_level(lines[0]), "station bay-2: not available");
    EXPECT_EQ(lines[1].substr(lines[1].find(' ') + 1),
              "warning bay-2.turntable: cannot open rtu /dev/ttyUSB9");
    // A station named by a file whose name holds a newline cannot forge a line.
    EXPECT_EQ(after_level(lines[2]), "bay\\n2.gyro: frame lost");
}

}  // namespace
}  // namespace gyrocal::daemon
