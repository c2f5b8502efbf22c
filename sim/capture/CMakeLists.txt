# Record and replay (README "Record and replay"): the capture format and its parser (the trust
# boundary of --replay, fuzzed by tests/fuzz/capture.cpp). No server, no physics.
add_library(gyrocal_sim_capture src/capture.cpp)
add_library(gyrocal::sim_capture ALIAS gyrocal_sim_capture)
target_include_directories(gyrocal_sim_capture PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_sim_capture PUBLIC gyrocal::api PRIVATE gyrocal_warnings)
