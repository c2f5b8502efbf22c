#pragma once
// `modbus-env`: the laboratory's temperature and humidity sensor (clause 6.2) over Modbus RTU
// (or TCP), its registers laid out by a map with the fields temperature_c and humidity_pct
// (config/protocols/env-modbus.yaml), both read in one request. The link's robustness is
// ModbusLink's: timeout, reconnect with backoff, bounded retries, statistics.
//
// Lifecycle as Device: connect() opens the link and reads the sensor once, so a sensor that
// does not answer fails the connect. Threading: one caller (the runner).

#include "gyrocal/api/environment_sensor.hpp"
#include "gyrocal/api/protocol/register_map.hpp"
#include "gyrocal/drivers/modbus/modbus_link.hpp"

namespace gyrocal::drivers::modbus {

struct EnvironmentConfig {
    LinkConfig link;
    protocol::RegisterMap map;
};

class ModbusEnvironmentSensor final : public EnvironmentSensor {
  public:
    static constexpr const char* kRequiredFields[] = {"temperature_c", "humidity_pct"};

    // Throws std::invalid_argument when the map lacks a required field. `log`: the host's
    // logger for this device (HostContext::logger); null: its link's failures go nowhere.
    ModbusEnvironmentSensor(std::string name, EnvironmentConfig config, Clock& clock,
                            std::shared_ptr<spdlog::logger> log = nullptr);

  protected:
    Result<void> do_connect() override;
    void do_disconnect() override;
    Result<EnvironmentReading> do_read() override;

  private:
    EnvironmentConfig config_;
    Clock& clock_;
    ModbusLink link_;
};

}  // namespace gyrocal::drivers::modbus
