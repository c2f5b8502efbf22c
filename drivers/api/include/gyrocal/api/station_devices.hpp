#pragma once
// The devices of one station, made from its parsed station file's driver: mappings by the plugins
// that provide their types:
//
//   turntable:   { driver: { type: modbus-turntable, transport: tcp, host: …, … } }
//   gyro:        { driver: { type: socketcan-gyro, … } }
//   trigger:     { driver: { type: host-trigger } }         (optional)
//   environment: { driver: { type: modbus-env, … } }        (optional)
//
// Ownership: the registry must outlive the devices (their code is in its plugins), and the
// devices must go before `host` (they may hold what it shares).

#include <spdlog/fwd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/environment_sensor.hpp"
#include "gyrocal/api/gyro_daq.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/trigger_timer.hpp"
#include "gyrocal/api/turntable.hpp"

namespace gyrocal::drivers {

struct StationDevices {
    std::unique_ptr<HostContext> host;
    std::unique_ptr<Turntable> turntable;
    std::unique_ptr<GyroDaq> gyro;
    std::unique_ptr<TriggerTimer> trigger;           // a host trigger when the file has none
    std::unique_ptr<EnvironmentSensor> environment;  // may be absent
    // What wire_triggers attached to the trigger (it holds pointers to them).
    std::vector<std::unique_ptr<TriggerTarget>> trigger_targets;

    StationDevices() = default;
    StationDevices(StationDevices&&) = default;
    StationDevices& operator=(StationDevices&&) = default;
    ~StationDevices();  // devices first, then the host context

    // The devices the station has, turntable first.
    std::vector<Device*> all() const;
};

// A station file as parsed once (procedures/station's Station holds one): what the device
// factories need of it. The file name is for diagnostics only; nothing here reads it.
struct StationDocument {
    std::string file;
    std::filesystem::path config_dir;  // relative paths in driver parameters resolve against it
    YAML::Node root;
};

// Creates every device the document names, through the plugins; connects none of them.
// `log` is the host's log (HostContext::log): each device logs to it under its role's name,
// "<log's name>.turntable", rate-limited on `clock`; null: the devices' lines go nowhere.
// Throws InputError with every problem at file:line:column (a missing turntable or gyro, a
// driver: that is not a mapping or lacks `type`, an unknown type, a type of the wrong kind, a
// plugin's own parameter errors); nothing is half-made: on any error no device is returned.
StationDevices load_station_devices(const StationDocument& station, const PluginRegistry& registry,
                                    Clock& clock, std::shared_ptr<spdlog::logger> log = nullptr);

// The trigger contract (docs/devices.md "Trigger contract"): makes every trigger reach what it
// must. A station without a trigger gets a HostTrigger named "trigger" (the DAQ's own software
// trigger is then the trigger). Attached to the trigger, in this order: the DAQ's software
// trigger when the medium does not reach the DAQ (a host timer), then the table's latch
// request when its latch is `command`. A `hardware` latch is wired outside the host; `none`
// is read at the trigger instant by the runner. Idempotent: the targets are attached afresh.
void wire_triggers(StationDevices& devices, Clock& clock);

// The driver: sections' shape without the plugins (for a reader that makes no device, e.g.
// `gyrocal analyze`): every driver: present is a mapping with a type. A station without
// devices is no error here; load_station_devices requires the turntable and the gyro.
void check_station_drivers(const StationDocument& station, DiagnosticSink& sink);

}  // namespace gyrocal::drivers
