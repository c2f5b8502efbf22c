# The checks before a night (issue 24 item 5): pure rules (checks.cpp), the environment history
# gyrocald keeps (history.cpp) and the gathering of the measurements (preflight.cpp), for the
# gyrocal CLI and gyrocald alike.
add_library(gyrocal_preflight
    src/checks.cpp
    src/history.cpp
    src/preflight.cpp)
add_library(gyrocal::preflight ALIAS gyrocal_preflight)
target_include_directories(gyrocal_preflight PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_preflight
    PUBLIC gyrocal::station gyrocal::engine gyrocal::api
    PRIVATE gyrocal::runner spdlog::spdlog gyrocal_warnings)
