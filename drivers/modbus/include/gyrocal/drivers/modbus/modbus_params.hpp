#pragma once
// The parameters of `modbus-turntable` and `modbus-env` in a station config: the driver
// mapping (its `type` key included and skipped), read through YamlMapReader so that every
// problem — a wrong type, a value out of range, an unknown key, a missing or bad register map
// — is reported at file:line:column. Keys of the other transport are unknown keys.

#include <optional>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/plugin.hpp"
#include "gyrocal/drivers/modbus/modbus_env.hpp"
#include "gyrocal/drivers/modbus/modbus_turntable.hpp"

namespace gyrocal::drivers::modbus {

// For `gyrocal drivers`: one parameter a line, "name: meaning (default)".
extern const char* const kTurntableParameters;
extern const char* const kEnvironmentParameters;

// nullopt when any diagnostic was added to `sink`. Relative register_map paths resolve
// against args.host->config_dir.
std::optional<TurntableConfig> parse_turntable_config(const FactoryArgs& args,
                                                      DiagnosticSink& sink);
std::optional<EnvironmentConfig> parse_environment_config(const FactoryArgs& args,
                                                          DiagnosticSink& sink);

}  // namespace gyrocal::drivers::modbus
