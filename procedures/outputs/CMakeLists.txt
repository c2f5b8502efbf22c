# A finished session's outputs (raw.csv, results.json, the certificate PDF and DCC), made one
# way for `gyrocal run` and the daemon (issue 29.3: the command line links this, not the
# daemon's session library).
add_library(gyrocal_outputs src/outputs.cpp)
add_library(gyrocal::outputs ALIAS gyrocal_outputs)
target_include_directories(gyrocal_outputs PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gyrocal_outputs
    PUBLIC gyrocal::runner gyrocal::station gyrocal::engine gyrocal::analysis gyrocal::report
           gyrocal::api
    PRIVATE nlohmann_json::nlohmann_json yaml-cpp gyrocal_warnings)
# One version, project(VERSION): what the outputs record as their software.
target_compile_definitions(gyrocal_outputs PRIVATE GYROCAL_RELEASE="${PROJECT_VERSION}")
