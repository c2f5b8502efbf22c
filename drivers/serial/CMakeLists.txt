# The serial drivers (libserial): the turntable's ASCII line protocol, the gyro DAQ's framed
# protocol and a modem-line trigger. A static PIC library that tests link directly, and the
# gyrocal-serial plugin that wraps it.
add_library(gyrocal_drivers_serial STATIC
    src/config.cpp
    src/framed_gyro.cpp
    src/line_turntable.cpp
    src/modem_trigger.cpp
    src/serial_link.cpp)
add_library(gyrocal::drivers_serial ALIAS gyrocal_drivers_serial)
target_include_directories(gyrocal_drivers_serial PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# libserial stays PRIVATE: serial_link.hpp only forward-declares LibSerial::SerialPort.
target_link_libraries(gyrocal_drivers_serial
    PUBLIC gyrocal::api
    PRIVATE PkgConfig::LIBSERIAL gyrocal_warnings)
set_target_properties(gyrocal_drivers_serial PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)

gyrocal_add_plugin(serial SOURCES src/plugin.cpp LIBS gyrocal_drivers_serial)
