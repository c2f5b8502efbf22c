# The daemon's alerts (docs/console.md "Alerts"): the `alerts:` section's parser, the rate limit, and the
# delivery by webhook (Boost.Beast, kept in delivery.cpp) and command, on the daemon's loop.
add_library(gyrocal_alerts
    src/config.cpp
    src/debouncer.cpp
    src/alerts.cpp
    src/delivery.cpp)
add_library(gyrocal::alerts ALIAS gyrocal_alerts)
target_include_directories(gyrocal_alerts PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_alerts
    PUBLIC Boost::headers nlohmann_json::nlohmann_json
    PRIVATE gyrocal::base spdlog::spdlog yaml-cpp Threads::Threads gyrocal_warnings)
# Boost.Asio's scheduler inlined here: the false positive daemon/gyrocald names.
set_source_files_properties(src/delivery.cpp src/alerts.cpp PROPERTIES
    COMPILE_OPTIONS "-Wno-null-dereference")
