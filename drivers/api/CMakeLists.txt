# Vocabulary types shared by every layer: units, time, results and input diagnostics.
add_library(gyrocal_api
    src/clock.cpp
    src/diagnostic.cpp
    src/pointing.cpp
    src/result.cpp
    src/yaml_reader.cpp)
add_library(gyrocal::api ALIAS gyrocal_api)
target_include_directories(gyrocal_api PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_api PUBLIC yaml-cpp PRIVATE gyrocal_warnings)
set_target_properties(gyrocal_api PROPERTIES POSITION_INDEPENDENT_CODE ON)
