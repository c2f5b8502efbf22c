# Raw readings (the analyze CSV), station Type B inputs, and the grouping of readings into the
# clause 7 items.
add_library(gyrocal_analysis
    src/analyze.cpp
    src/plausibility.cpp
    src/raw_csv.cpp
    src/result_set.cpp
    src/station_inputs.cpp)
add_library(gyrocal::analysis ALIAS gyrocal_analysis)
target_include_directories(gyrocal_analysis PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_analysis
    PUBLIC gyrocal::metrology gyrocal::results gyrocal::base
    PRIVATE gyrocal_warnings)
