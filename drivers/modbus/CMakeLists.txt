# modbus-turntable and modbus-env over libmodbus: the driver code as a static (PIC) library that
# tests link directly, and the gyrocal-modbus plugin module over it.
add_library(gyrocal_drivers_modbus STATIC
    src/modbus_env.cpp
    src/modbus_link.cpp
    src/modbus_params.cpp
    src/modbus_turntable.cpp)
add_library(gyrocal::drivers_modbus ALIAS gyrocal_drivers_modbus)
target_include_directories(gyrocal_drivers_modbus PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# libmodbus stays PRIVATE: the public headers only forward-declare its context.
target_link_libraries(gyrocal_drivers_modbus PUBLIC gyrocal::api
                                             PRIVATE PkgConfig::MODBUS gyrocal_warnings)
set_target_properties(gyrocal_drivers_modbus PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)

gyrocal_add_plugin(modbus SOURCES src/plugin.cpp LIBS gyrocal::drivers_modbus)
