# The simulator's links, one table (issue 29 item 2): each protocol server of a simulated
# station, the name its config keys, faults, endpoints line and capture files use, the device
# behind it, the protocol it speaks, the kind of endpoint it listens on and the server class
# that serves it. Header-only: the config, the servers, the capture format and gyrocal-sim all
# read it, and the capture library must not link the servers.
add_library(gyrocal_sim_links INTERFACE)
add_library(gyrocal::sim_links ALIAS gyrocal_sim_links)
target_include_directories(gyrocal_sim_links INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
