#pragma once
// Parameters of the serial drivers, read from a station file's `driver:` mapping with every
// problem reported at file:line:column (YamlMapReader; unknown keys are errors, `type` is the
// registry's).

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <optional>
#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/turntable.hpp"
#include "gyrocal/drivers/serial/serial_link.hpp"

namespace gyrocal::drivers::serial {

// serial-turntable and serial-gyro: a request/reply link.
struct LinkParams {
    std::string device;
    std::int64_t baud = 115200;
    int timeout_ms = 500;       // real time for one reply (the serial read timeout)
    int retries = 2;            // further attempts after a timeout or a damaged reply
    int poll_interval_ms = 10;  // station-clock step while waiting for a latch
    int reconnect_ms = 5000;    // real time a hung-up device has to reappear (0: one try)
};

struct TurntableParams {
    LinkParams link;
    double max_rate_deg_s = 300.0;
    double accel_deg_s2 = 0.0;             // 0: the controller does not say
    LatchMode latch = LatchMode::command;  // TRG then LAT?; hardware: LAT? only; none
};

struct GyroParams {
    LinkParams link;
    int counter_bits = 32;  // the DAQ's counter width, 16 or 32
};

struct ModemTriggerParams {
    std::string device;
    ModemLine line = ModemLine::rts;
    double pulse_ms = 1.0;
    bool active_low = false;  // the pulse drives the line low (released = asserted)
};

// Each returns nothing when a diagnostic was added to `sink`. `prefix` names the mapping in
// messages ("turntable.driver").
std::optional<TurntableParams> read_turntable_params(const YAML::Node& node,
                                                     const std::string& prefix,
                                                     const std::string& file, DiagnosticSink& sink);
std::optional<GyroParams> read_gyro_params(const YAML::Node& node, const std::string& prefix,
                                           const std::string& file, DiagnosticSink& sink);
std::optional<ModemTriggerParams> read_modem_trigger_params(const YAML::Node& node,
                                                            const std::string& prefix,
                                                            const std::string& file,
                                                            DiagnosticSink& sink);

// The parameter lists the plugin publishes ("name: meaning (default)", one per line).
extern const char* const kTurntableParameters;
extern const char* const kGyroParameters;
extern const char* const kModemTriggerParameters;

}  // namespace gyrocal::drivers::serial
