#include "gyrocal/drivers/modbus/modbus_env.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace gyrocal::drivers::modbus {

ModbusEnvironmentSensor::ModbusEnvironmentSensor(std::string name, EnvironmentConfig config,
                                                 Clock& clock, std::shared_ptr<spdlog::logger> log)
    : EnvironmentSensor(std::move(name)),
      config_(std::move(config)),
      clock_(clock),
      link_(
          config_.link, clock, this->name(),
          [this](const std::function<void(DeviceStats&)>& f) { update_stats(f); }, std::move(log)) {
    for (const char* required : kRequiredFields) {
        if (config_.map.find(required) == nullptr) {
            throw std::invalid_argument("register map '" + config_.map.name + "' has no field '" +
                                        required + "'");
        }
    }
    const auto& t = config_.map.at("temperature_c");
    const auto& h = config_.map.at("humidity_pct");
    if (std::max(t.end_address(), h.end_address()) - std::min(t.address, h.address) > 125) {
        throw std::invalid_argument("register map '" + config_.map.name +
                                    "': temperature_c and humidity_pct are more than 125 "
                                    "registers apart");
    }
}

Result<void> ModbusEnvironmentSensor::do_connect() {
    if (auto r = link_.open(); !r) {
        return r;
    }
    if (auto r = do_read(); !r) {
        link_.close();
        return r.error();
    }
    return {};
}

void ModbusEnvironmentSensor::do_disconnect() {
    link_.close();
}

Result<EnvironmentReading> ModbusEnvironmentSensor::do_read() {
    const auto& t = config_.map.at("temperature_c");
    const auto& h = config_.map.at("humidity_pct");
    const int lo = std::min(t.address, h.address);
    const int hi = std::max(t.end_address(), h.end_address());
    std::array<std::uint16_t, 125> words{};
    const auto span = std::span(words).first(static_cast<std::size_t>(hi - lo));
    if (auto r = link_.read(lo, span); !r) {
        return r.error();
    }
    const auto value = [&](const protocol::RegisterField& f) {
        return protocol::decode_field(f, span.subspan(static_cast<std::size_t>(f.address - lo),
                                                      protocol::word_count(f.type)));
    };
    return EnvironmentReading{value(t), value(h), clock_.now()};
}

}  // namespace gyrocal::drivers::modbus
