# The device ABI (issue 29 item 3): the device interfaces, the plugin entry point and its
# registry, the rate-limited loggers a host lends its devices, and the pure wire-protocol
# codecs that the simulator serves and the drivers speak. The vocabulary below it (units,
# results, clock, files, YAML) is drivers/base.
add_library(gyrocal_api
    src/device.cpp
    src/device_log.cpp
    src/host_trigger.cpp
    src/plugin_registry.cpp
    src/station_devices.cpp
    src/protocol/can_frame.cpp
    src/protocol/counter_unwrapper.cpp
    src/protocol/gyro_can.cpp
    src/protocol/latch_fifo.cpp
    src/protocol/line_protocol.cpp
    src/protocol/modbus_crc.cpp
    src/protocol/register_map.cpp
    src/protocol/sample_sequencer.cpp
    src/protocol/serial_gyro.cpp
    src/protocol/yaml_support.cpp)
add_library(gyrocal::api ALIAS gyrocal_api)

# The ABI's stamp: the hash of the headers a plugin and its host share (the interfaces here
# and the base headers they include; not protocol/, whose codecs each side compiles in).
include(${PROJECT_SOURCE_DIR}/cmake/GyrocalAbiStamp.cmake)
file(GLOB abi_roots RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/include
     ${CMAKE_CURRENT_SOURCE_DIR}/include/gyrocal/api/*.hpp)
gyrocal_abi_stamp(GYROCAL_ABI_STAMP
    ROOTS ${abi_roots}
    INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/drivers/base/include
    FILES abi_files)
set(GYROCAL_ABI_STAMP ${GYROCAL_ABI_STAMP} PARENT_SCOPE)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${abi_files}
             ${CMAKE_CURRENT_SOURCE_DIR}/include/gyrocal/api/abi_stamp.hpp.in)
set(abi_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
gyrocal_write_abi_stamp(${GYROCAL_ABI_STAMP} ${abi_dir})
message(STATUS "plugin ABI stamp ${GYROCAL_ABI_STAMP}")

target_include_directories(gyrocal_api PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${abi_dir}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PUBLIC: the base's types are in every interface, plugin.hpp and device_log.hpp hand out
# spdlog loggers, and the registry's dlopen() is libdl's.
target_link_libraries(gyrocal_api PUBLIC gyrocal::base spdlog::spdlog ${CMAKE_DL_LIBS}
                                  PRIVATE gyrocal_warnings)
target_compile_definitions(gyrocal_api PRIVATE
    GYROCAL_BUILD_PLUGIN_DIR="${GYROCAL_PLUGIN_BUILD_DIR}"
    GYROCAL_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}")
set_target_properties(gyrocal_api PROPERTIES POSITION_INDEPENDENT_CODE ON)
