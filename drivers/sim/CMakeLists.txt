# The in-process simulated devices: the station's embedded default.
add_library(gyrocal_drivers_sim STATIC src/sim_devices.cpp)
add_library(gyrocal::drivers_sim ALIAS gyrocal_drivers_sim)
set_target_properties(gyrocal_drivers_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(gyrocal_drivers_sim PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_drivers_sim PUBLIC gyrocal::api gyrocal::sim_physics
                                          PRIVATE gyrocal_warnings)

gyrocal_add_plugin(sim SOURCES src/plugin.cpp LIBS gyrocal::drivers_sim gyrocal::sim_config)
