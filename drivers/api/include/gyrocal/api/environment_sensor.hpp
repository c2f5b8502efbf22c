#pragma once
// The laboratory's temperature and humidity (clause 6.2). Lifecycle and threading as Device.

#include "gyrocal/api/clock.hpp"
#include "gyrocal/api/device.hpp"

namespace gyrocal::drivers {

struct EnvironmentReading {
    double temperature_c = 0.0;
    double humidity_pct = 0.0;
    Clock::time_point t;
};

class EnvironmentSensor : public Device {
  public:
    explicit EnvironmentSensor(std::string name)
        : Device(DeviceKind::environment, std::move(name)) {}
    Result<EnvironmentReading> read();

  protected:
    virtual Result<EnvironmentReading> do_read() = 0;
};

}  // namespace gyrocal::drivers
