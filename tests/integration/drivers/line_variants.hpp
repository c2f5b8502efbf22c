#pragma once
// The two drivers of the turntable line protocol, for tests that run each case with both
// (issue 28.2): the native serial-turntable (LineTurntable) and stream-turntable with the
// project's own protocol file, config/protocols/line-turntable.yaml. Each case is the same
// test on the same simulator; only the driver differs.

#include <spdlog/logger.h>

#include <memory>
#include <string>

#include "gyrocal/drivers/serial/line_turntable.hpp"
#include "gyrocal/drivers/stream/stream_turntable.hpp"

namespace gyrocal::drivers::serial {

enum class LineDriver { native, stream };

inline std::string line_driver_name(const ::testing::TestParamInfo<LineDriver>& info) {
    return info.param == LineDriver::native ? "native" : "stream";
}

inline std::unique_ptr<Turntable> make_line_table(LineDriver driver, const TurntableParams& p,
                                                  Clock& clock,
                                                  std::shared_ptr<spdlog::logger> log = nullptr) {
    if (driver == LineDriver::native) {
        return std::make_unique<LineTurntable>("turntable", p, clock, std::move(log));
    }
    stream::StreamParams s;
    s.protocol_path = GYROCAL_LINE_PROTOCOL_FILE;
    s.device = p.link.device;
    s.baud = p.link.baud;
    s.timeout_ms = p.link.timeout_ms;
    s.retries = p.link.retries;
    s.poll_interval_ms = p.link.poll_interval_ms;
    s.reconnect_ms = p.link.reconnect_ms;
    s.max_rate_deg_s = p.max_rate_deg_s;
    s.accel_deg_s2 = p.accel_deg_s2;
    s.latch = p.latch;
    return std::make_unique<stream::StreamTurntable>(
        "turntable", s, stream::load_protocol(s.protocol_path), clock, std::move(log));
}

}  // namespace gyrocal::drivers::serial
