# A calibration session as the daemon runs it (resume, pause, suspenders, prompts over the
# journal), and its outputs from the journal's record (record_outputs, over procedures/outputs).
add_library(gyrocal_session
    src/device_stats.cpp
    src/record_outputs.cpp
    src/session.cpp
    src/static_record.cpp
    src/premises.cpp
    src/suspension.cpp
    src/suspenders.cpp)
add_library(gyrocal::session ALIAS gyrocal_session)
target_include_directories(gyrocal_session PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC report: outputs.hpp names the certificate's data (it used to come through the station).
target_link_libraries(gyrocal_session
    PUBLIC gyrocal::outputs gyrocal::runner gyrocal::journal gyrocal::station gyrocal::engine
           gyrocal::analysis gyrocal::api gyrocal::report nlohmann_json::nlohmann_json
    PRIVATE yaml-cpp Threads::Threads gyrocal_warnings)
