# The session journal: sessions, events, runs, readings, results and certificates in SQLite.
add_library(gyrocal_journal src/journal.cpp src/latency_histogram.cpp)
add_library(gyrocal::journal ALIAS gyrocal_journal)
target_include_directories(gyrocal_journal PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_journal PUBLIC gyrocal::analysis gyrocal::api
                                      PRIVATE SQLite::SQLite3 gyrocal_warnings)
