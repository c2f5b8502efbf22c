#pragma once
// The devices of one station, made from its station file's driver: mappings by the plugins
// that provide their types:
//
//   turntable:   { driver: { type: modbus-turntable, transport: tcp, host: …, … } }
//   gyro:        { driver: { type: socketcan-gyro, … } }
//   trigger:     { driver: { type: host-trigger } }         (optional)
//   environment: { driver: { type: modbus-env, … } }        (optional)
//
// Ownership: the registry must outlive the devices (their code is in its plugins), and the
// devices must go before `host` (they may hold what it shares).

#include <filesystem>
#include <memory>
#include <vector>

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
    std::unique_ptr<TriggerTimer> trigger;           // may be absent
    std::unique_ptr<EnvironmentSensor> environment;  // may be absent

    StationDevices() = default;
    StationDevices(StationDevices&&) = default;
    StationDevices& operator=(StationDevices&&) = default;
    ~StationDevices();  // devices first, then the host context

    // The devices the station has, turntable first.
    std::vector<Device*> all() const;
};

// Creates every device the file names. Throws InputError with every problem at
// file:line:column (a missing turntable or gyro, a driver: that is not a mapping or lacks
// `type`, an unknown type, a type of the wrong kind, a plugin's own parameter errors);
// nothing is half-made: on any error no device is returned.
StationDevices load_station_devices(const std::filesystem::path& station_file,
                                    const PluginRegistry& registry, Clock& clock);

// A station file with a `sim:` section is the simulated station: it runs on a virtual clock.
// Throws InputError when the file cannot be read or parsed.
bool station_is_simulated(const std::filesystem::path& station_file);

}  // namespace gyrocal::drivers
