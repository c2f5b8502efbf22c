# The in-process simulated devices: the station's embedded default. A static PIC library that
# tests link directly, and the `sim` plugin (gyrocal-sim.so, in the plugin folder with the
# drivers') that makes them from the station's sim: section.
add_library(gyrocal_sim_devices STATIC src/sim_devices.cpp)
add_library(gyrocal::sim_devices ALIAS gyrocal_sim_devices)
set_target_properties(gyrocal_sim_devices PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(gyrocal_sim_devices PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_sim_devices PUBLIC gyrocal::api gyrocal::sim_physics
                                          PRIVATE gyrocal_warnings)

# The physics and the sim: section's parser; not sim_servers, which would bring libmodbus.
gyrocal_add_plugin(sim SOURCES src/plugin.cpp LIBS gyrocal::sim_devices gyrocal::sim_config)
