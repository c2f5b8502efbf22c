# Triggers that need no device library: the host-timer trigger, as a small static library
# (PIC, so the plugin can hold it; tests link it directly) and the plugin gyrocal-trigger.so.
add_library(gyrocal_drivers_trigger STATIC src/host_trigger.cpp)
add_library(gyrocal::drivers_trigger ALIAS gyrocal_drivers_trigger)
target_include_directories(gyrocal_drivers_trigger PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_drivers_trigger PUBLIC gyrocal::api PRIVATE gyrocal_warnings)
set_target_properties(gyrocal_drivers_trigger PROPERTIES POSITION_INDEPENDENT_CODE ON)

gyrocal_add_plugin(trigger SOURCES src/plugin.cpp LIBS gyrocal::drivers_trigger)
