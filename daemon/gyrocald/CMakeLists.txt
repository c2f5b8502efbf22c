# gyrocald, the station daemon: its config, log, control socket and sessions over a library
# the tests link, and a thin main().
# server.hpp says which file owns which part of the Server.
add_library(gyrocal_daemon
    src/config.cpp
    src/control_verbs.cpp
    src/event_fanout.cpp
    src/issue.cpp
    src/issue_verb.cpp
    src/logging.cpp
    src/preflight_verb.cpp
    src/read_verbs.cpp
    src/reanalyse_verb.cpp
    src/recorded_procedure.cpp
    src/sd_notify.cpp
    src/server.cpp
    src/session_registry.cpp
    src/start_policy.cpp
    src/start_verb.cpp
    src/station_key_start.cpp
    src/station_probe.cpp
    src/token_verbs.cpp
    src/transport.cpp
    src/watchdog.cpp)
add_library(gyrocal::daemon ALIAS gyrocal_daemon)
target_include_directories(gyrocal_daemon PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_daemon
    PUBLIC gyrocal::session gyrocal::station gyrocal::control_protocol gyrocal::journal gyrocal::api
           gyrocal::runner gyrocal::report gyrocal::http gyrocal::tokens gyrocal::alerts
           gyrocal::preflight
           Boost::headers
    PRIVATE gyrocal::engine gyrocal::metrics spdlog::spdlog yaml-cpp gyrocal_warnings)

# GCC 12 at -O2 reports a null dereference inside Boost.Asio's scheduler (inlined into our
# files, so it is not silenced as a system header): a false positive in code we do not own.
# Under TSan GCC also warns that std::atomic_thread_fence, which Asio's std_fenced_block puts
# around every handler it runs, is not modelled: that can only make TSan report a race the
# fence orders, never hide one, and our code has no fence.
set(_asio_false_positives -Wno-null-dereference)
if(GYROCAL_SANITIZE STREQUAL "thread")
    list(APPEND _asio_false_positives -Wno-tsan)
endif()
set_source_files_properties(src/server.cpp src/transport.cpp src/event_fanout.cpp
                            src/start_verb.cpp src/issue_verb.cpp src/issue.cpp src/reanalyse_verb.cpp src/preflight_verb.cpp src/main.cpp PROPERTIES
    COMPILE_OPTIONS "${_asio_false_positives}")

add_executable(gyrocald src/main.cpp)
target_link_libraries(gyrocald PRIVATE gyrocal::daemon spdlog::spdlog CLI11::CLI11 gyrocal_warnings)
install(TARGETS gyrocald RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
