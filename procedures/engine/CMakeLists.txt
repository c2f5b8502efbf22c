# The procedure language: YAML procedure files compiled into a flat plan of primitive
# operations, validated against the station's limits, with a dry-run time estimate.
add_library(gyrocal_engine
    src/compiler.cpp
    src/compiler_steps.cpp
    src/estimate.cpp
    src/expression.cpp
    src/plan.cpp
    src/quantity.cpp)
add_library(gyrocal::engine ALIAS gyrocal_engine)
target_include_directories(gyrocal_engine PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_engine
    PUBLIC gyrocal::base gyrocal::results
    PRIVATE yaml-cpp gyrocal_warnings)
