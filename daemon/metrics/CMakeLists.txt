# The daemon's Prometheus metrics (docs/console.md "Metrics"): a writer of the text exposition format
# and the page made from the daemon's status, list and the journal's commit histogram.
add_library(gyrocal_metrics src/exposition.cpp src/metrics.cpp)
add_library(gyrocal::metrics ALIAS gyrocal_metrics)
target_include_directories(gyrocal_metrics PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_metrics PUBLIC gyrocal::journal nlohmann_json::nlohmann_json
                                      PRIVATE gyrocal_warnings)
