# The gyro DAQ on CAN and the CAN SYNC trigger: the driver classes as a small static library
# (PIC, so the plugin can hold it; tests link it directly), and the plugin gyrocal-can.so.
add_library(gyrocal_drivers_can STATIC
    src/can_carrier.cpp
    src/can_sync_trigger.cpp
    src/socketcan_gyro.cpp)
add_library(gyrocal::drivers_can ALIAS gyrocal_drivers_can)
target_include_directories(gyrocal_drivers_can PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_drivers_can PUBLIC gyrocal::api PRIVATE gyrocal_warnings)
set_target_properties(gyrocal_drivers_can PROPERTIES POSITION_INDEPENDENT_CODE ON)

gyrocal_add_plugin(can SOURCES src/plugin.cpp LIBS gyrocal::drivers_can)
