# The gyrocal command line: a thin main() over a library the tests link.
add_library(gyrocal_cli
    src/allan_command.cpp
    src/analyze_command.cpp
    src/atomic_file.cpp
    src/cli.cpp
    src/client_connection.cpp
    src/client_support.cpp
    src/completion.cpp
    src/control_commands.cpp
    src/drivers_command.cpp
    src/key_command.cpp
    src/export_command.cpp
    src/preflight_command.cpp
    src/probe_command.cpp
    src/query_commands.cpp
    src/records_command.cpp
    src/run_command.cpp
    src/token_commands.cpp
    src/validate_command.cpp
    src/verify_command.cpp
    src/watch_command.cpp)
add_library(gyrocal::cli ALIAS gyrocal_cli)
target_include_directories(gyrocal_cli PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: client_connection.hpp hands out the control protocol's types.
target_link_libraries(gyrocal_cli PUBLIC gyrocal::report gyrocal::control_protocol
                            PRIVATE gyrocal::engine gyrocal::journal gyrocal::preflight gyrocal::outputs gyrocal::records gyrocal::archive gyrocal::runner gyrocal::session
                                    gyrocal::station gyrocal::drivers_stream
                                    spdlog::spdlog CLI11::CLI11 gyrocal_warnings)

add_executable(gyrocal src/main.cpp)
target_link_libraries(gyrocal PRIVATE gyrocal::cli gyrocal_warnings)
install(TARGETS gyrocal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Bash completion, generated from the same CLI11 definitions the program parses with.
set(GYROCAL_BASH_COMPLETION ${PROJECT_BINARY_DIR}/completion/gyrocal)
add_custom_command(TARGET gyrocal POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/completion
    COMMAND gyrocal completion bash > ${GYROCAL_BASH_COMPLETION}
    BYPRODUCTS ${GYROCAL_BASH_COMPLETION}
    COMMENT "Generating the bash completion for gyrocal"
    VERBATIM)
install(FILES ${GYROCAL_BASH_COMPLETION}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
