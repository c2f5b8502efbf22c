# Vocabulary types shared by every layer: units, time, results and input diagnostics; the plugin
# ABI, its registry and the rate-limited loggers a host lends its devices; the YAML reader every
# config goes through; and the pure wire-protocol codecs that the simulator serves and the
# drivers speak.
add_library(gyrocal_api
    src/base64.cpp
    src/file_io.cpp
    src/clock.cpp
    src/device.cpp
    src/device_log.cpp
    src/diagnostic.cpp
    src/host_trigger.cpp
    src/plugin_registry.cpp
    src/station_devices.cpp
    src/pointing.cpp
    src/result.cpp
    src/sha256.cpp
    src/yaml_reader.cpp
    src/protocol/can_frame.cpp
    src/protocol/counter_unwrapper.cpp
    src/protocol/gyro_can.cpp
    src/protocol/line_protocol.cpp
    src/protocol/modbus_crc.cpp
    src/protocol/register_map.cpp
    src/protocol/sample_sequencer.cpp
    src/protocol/serial_gyro.cpp
    src/protocol/yaml_support.cpp)
add_library(gyrocal::api ALIAS gyrocal_api)
target_include_directories(gyrocal_api PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PUBLIC: yaml_reader.hpp hands out YAML nodes, plugin.hpp and device_log.hpp spdlog loggers.
# PRIVATE: libcrypto (SHA-256, base64) stays behind sha256.hpp and base64.hpp.
target_link_libraries(gyrocal_api PUBLIC yaml-cpp spdlog::spdlog ${CMAKE_DL_LIBS}
                                  PRIVATE OpenSSL::Crypto gyrocal_warnings)
target_compile_definitions(gyrocal_api PRIVATE
    GYROCAL_BUILD_PLUGIN_DIR="${GYROCAL_PLUGIN_BUILD_DIR}"
    GYROCAL_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
set_target_properties(gyrocal_api PROPERTIES POSITION_INDEPENDENT_CODE ON)
