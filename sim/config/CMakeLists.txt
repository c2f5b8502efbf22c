# The simulator's configuration: the one parser of a station file's sim: section (physics,
# servers, faults). Data and validation only, no I/O beyond reading the file: gyrocal-sim and
# the protocol servers take it, and so does the in-process sim plugin, which must not link
# the servers or libmodbus.
add_library(gyrocal_sim_config src/sim_config.cpp)
add_library(gyrocal::sim_config ALIAS gyrocal_sim_config)
target_include_directories(gyrocal_sim_config PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: sim_config.hpp hands out SimParams and takes a SimStation and YAML nodes.
target_link_libraries(gyrocal_sim_config PUBLIC gyrocal::api gyrocal::sim_physics gyrocal::sim_links
                                         PRIVATE gyrocal_warnings)
set_target_properties(gyrocal_sim_config PROPERTIES POSITION_INDEPENDENT_CODE ON)
