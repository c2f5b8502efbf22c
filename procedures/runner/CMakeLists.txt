# Runs a compiled procedure on a station's devices and collects the raw readings.
add_library(gyrocal_runner src/runner.cpp src/runner_static.cpp src/device_lifecycle.cpp
                           src/in_position.cpp src/counter_follow.cpp)
add_library(gyrocal::runner ALIAS gyrocal_runner)
target_include_directories(gyrocal_runner PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_runner PUBLIC gyrocal::engine gyrocal::analysis gyrocal::api
                                     PRIVATE gyrocal_warnings)
