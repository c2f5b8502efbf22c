# Record and replay (docs/simulator.md "Record and replay"): the capture format and its parser (the trust
# boundary of --replay, fuzzed by tests/fuzz/capture.cpp), the recording tap that stands in
# front of a protocol server, and the replayer that serves a capture back. No server, no
# physics: gyrocal-sim puts the taps in front of sim/servers.
add_library(gyrocal_sim_capture
    src/capture.cpp
    src/record.cpp
    src/replay.cpp
    src/sockets.cpp)
add_library(gyrocal::sim_capture ALIAS gyrocal_sim_capture)
target_include_directories(gyrocal_sim_capture PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: record.hpp takes a gyrocal::Clock.
target_link_libraries(gyrocal_sim_capture PUBLIC gyrocal::api
                                          PRIVATE gyrocal::sim_links Threads::Threads gyrocal_warnings)
