# A calibration session as the daemon runs it (resume, pause, suspenders, prompts over the
# journal), and the outputs `gyrocal run` shares with it.
add_library(gyrocal_session
    src/device_stats.cpp
    src/outputs.cpp
    src/record_outputs.cpp
    src/session.cpp
    src/premises.cpp
    src/suspension.cpp
    src/suspenders.cpp)
add_library(gyrocal::session ALIAS gyrocal_session)
target_include_directories(gyrocal_session PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_session
    PUBLIC gyrocal::runner gyrocal::journal gyrocal::station gyrocal::engine gyrocal::analysis
           gyrocal::api nlohmann_json::nlohmann_json
    PRIVATE gyrocal::report yaml-cpp Threads::Threads gyrocal_warnings)
# One version, project(VERSION): what the outputs record as their software.
target_compile_definitions(gyrocal_session PRIVATE GYROCAL_RELEASE="${PROJECT_VERSION}")
