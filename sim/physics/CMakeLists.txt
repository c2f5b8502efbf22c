# The simulator's physics: turntable, gyro, laboratory. Pure computation on station time.
add_library(gyrocal_sim_physics
    src/environment_model.cpp
    src/gyro_model.cpp
    src/random.cpp
    src/sim_station.cpp
    src/turntable_model.cpp)
add_library(gyrocal::sim_physics ALIAS gyrocal_sim_physics)
target_include_directories(gyrocal_sim_physics PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_sim_physics PUBLIC gyrocal::api PRIVATE gyrocal_warnings)
set_target_properties(gyrocal_sim_physics PROPERTIES POSITION_INDEPENDENT_CODE ON)
