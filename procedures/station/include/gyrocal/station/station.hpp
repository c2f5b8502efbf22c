#pragma once
// The station model: a station file read once (the YAML reader's checked, bounded read: an
// unreadable file is an error, never an empty text), parsed once and checked whole into one value
// that every consumer takes: the procedure compiler its limits, the analysis its Type B inputs, the
// device factory its document, the outputs its identity and SHA-256, `gyrocal run`,
// `validate` and `analyze`, and the daemon's probe, `start`, `--check` and sessions. A
// session builds its value from the journal's snapshot of the text, never from the file.
//
// The schema (docs/station.md "Station file"), each key read by one owner:
//   station:     { name, id, location }                        this model
//   site:        { latitude_deg (analysis), name }
//   turntable:   { mpe_arcsec (analysis), max_rate_deg_s, accel_deg_s2, pointing_time_s,
//                  motorised_pointing, initial_pointing (engine), driver (the plugins), and
//                  the standard's manufacturer, model, serial, certificate, calibrated_by, due }
//   gyro:        { tilt_deg, drift_deg_h (analysis), driver }
//   trigger:     { driver, the standard's keys }   environment: { driver, the standard's keys }
//   procedure:   { max_read_delay_s (analysis) }
//   sim:         the sim plugin (sim.turntable's limits: the engine)
// An unknown key, a duplicate key anywhere in the document, a wrong type or a value out of
// range is an error at file:line:column with the key.
//
// Threads: a Station's `root` is shared by its copies (yaml-cpp nodes share their document),
// so a Station and its copies are used by one thread at a time; a session parses its own.

#include <spdlog/fwd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/analysis/station_inputs.hpp"
#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/engine/plan.hpp"

namespace gyrocal::station {

// A reference standard or piece of measuring equipment as the station file states it, for the
// certificate (17025 7.8.4.1) and the check of its due date: the turntable (clause 6.1), the
// trigger timer and the environment sensor (clause 6.2), each from the keys
// {manufacturer, model, serial, certificate, calibrated_by, due} of its section.
struct StandardIdentity {
    std::string role;  // turntable, trigger, environment
    std::string manufacturer;
    std::string model;
    std::string serial;
    std::string certificate;    // its own calibration certificate's number
    std::string calibrated_by;  // who calibrated it
    std::string due;            // YYYY-MM-DD, checked; empty when not stated
};

// "2026-01-31": four digits, a month 01–12, a day that month has (leap years too).
bool is_iso_date(const std::string& text);

// The standards whose due date lies before `date` (YYYY-MM-DD): what `start` and `gyrocal run`
// refuse without `--override`.
std::vector<StandardIdentity> standards_due(const std::vector<StandardIdentity>& standards,
                                            const std::string& date);
// "turntable ACME T-1 serial 42 (certificate C-1) was due 2026-01-31".
std::string describe_due(const StandardIdentity& standard);

struct Station {
    std::string file;                  // the name it was read under (diagnostics, records)
    std::filesystem::path config_dir;  // relative paths in it resolve against this folder
    std::string text;                  // exactly the bytes parsed: what a journal snapshots
    std::string sha256;                // of `text`, 64 lowercase hex digits
    YAML::Node root;                   // the parsed document
    std::string name;                  // station.name; empty when absent
    std::string location;              // station.location; empty when absent
    StandardIdentity turntable;        // turntable.{manufacturer, model, serial, …}
    // The standards with any identity stated: the turntable always, the trigger and the
    // environment sensor when their sections say what they are.
    std::vector<StandardIdentity> standards;
    engine::StationLimits limits;
    analysis::StationInputs inputs;
    bool simulated = false;  // it has a sim: section: it runs on a virtual clock

    // What the device factories take.
    drivers::StationDocument document() const;
};

// Parses and checks a station file's text; `file` names it in diagnostics (and relative
// paths resolve against its folder). Throws InputError with every problem found, in file
// order, each at file:line:column with its key; a YAML syntax error is one such problem.
//
// With `plugins`, the devices are also made through the plugins, and let go without being
// connected: a missing turntable or gyro, an unknown driver type and every parameter a
// factory refuses (the sim plugin: the whole sim: section) are errors too. This is the check
// behind `gyrocal run` and `validate`, and the daemon's probe, `start` and `--check`. Without
// it (`gyrocal analyze`, which makes no device and need not have the drivers installed) only
// the driver: mappings' shape is checked, and a station without devices is no error.
Station parse_station(std::string text, std::string file,
                      const drivers::PluginRegistry* plugins = nullptr);

// Reads the file (read_yaml_text: a missing file, a directory, anything but a regular file or
// a file beyond the YAML size limit is an InputError naming it), then parse_station.
Station load_station(const std::filesystem::path& path,
                     const drivers::PluginRegistry* plugins = nullptr);

// The station's devices, unconnected (drivers::load_station_devices on its document), each
// logging to `log` under its role's name (null: nowhere).
drivers::StationDevices make_devices(const Station& station, const drivers::PluginRegistry& plugins,
                                     Clock& clock, std::shared_ptr<spdlog::logger> log = nullptr);

}  // namespace gyrocal::station
