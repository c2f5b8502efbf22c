# The gyrocal command line: a thin main() over a library the tests link.
add_library(gyrocal_cli
    src/analyze_command.cpp
    src/atomic_file.cpp
    src/cli.cpp
    src/client_connection.cpp
    src/client_support.cpp
    src/control_commands.cpp
    src/drivers_command.cpp
    src/export_command.cpp
    src/query_commands.cpp
    src/run_command.cpp
    src/validate_command.cpp
    src/verify_command.cpp
    src/watch_command.cpp)
add_library(gyrocal::cli ALIAS gyrocal_cli)
target_include_directories(gyrocal_cli PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: client_connection.hpp hands out the control protocol's types.
target_link_libraries(gyrocal_cli PUBLIC gyrocal::report gyrocal::control_protocol
                            PRIVATE gyrocal::engine gyrocal::journal gyrocal::runner gyrocal::session
                                    gyrocal::station
                                    spdlog::spdlog gyrocal_warnings)

add_executable(gyrocal src/main.cpp)
target_link_libraries(gyrocal PRIVATE gyrocal::cli gyrocal_warnings)
install(TARGETS gyrocal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
