gyrocal_add_test(cli_test LABEL unit
    SOURCES
        allan_command_test.cpp
        analyze_command_test.cpp
        cli11_test.cpp
        client_commands_test.cpp
        client_connection_test.cpp
        fake_daemon.cpp
        validate_command_test.cpp
    LIBS gyrocal::cli nlohmann_json::nlohmann_json)
target_include_directories(cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(cli_test PRIVATE GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(cli_test gyrocal_plugin_sim gyrocal_plugin_serial)
# GCC 12 at -O2 sees a null dereference inside nlohmann::json::value() (a false positive).
set_source_files_properties(fake_daemon.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The installed program itself: its real exit codes, as a shell or a script sees them.
add_test(NAME gyrocal.analyze_example_json
         COMMAND gyrocal analyze ${PROJECT_SOURCE_DIR}/tests/data/example-session.csv
                 --station ${PROJECT_SOURCE_DIR}/tests/data/example-station.yaml --json)
set_tests_properties(gyrocal.analyze_example_json PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "\"U_arcsec\"")
add_test(NAME gyrocal.analyze_bad_file_fails
         COMMAND gyrocal analyze ${PROJECT_SOURCE_DIR}/tests/data/does-not-exist.csv)
set_tests_properties(gyrocal.analyze_bad_file_fails PROPERTIES LABELS unit WILL_FAIL TRUE)
add_test(NAME gyrocal.unknown_command_fails COMMAND gyrocal calibrate-everything)
set_tests_properties(gyrocal.unknown_command_fails PROPERTIES LABELS unit WILL_FAIL TRUE)
add_test(NAME gyrocal.validate_full_campaign
         COMMAND gyrocal validate --station ${PROJECT_SOURCE_DIR}/config/sim.yaml
                 --procedure ${PROJECT_SOURCE_DIR}/procedures/clause7/full.yaml --json)
set_tests_properties(gyrocal.validate_full_campaign PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "\"valid\": true")

# The bash completion the build generates from the same definitions (daemon/cli/CMakeLists.txt).
add_test(NAME gyrocal.bash_completion
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/completion_test.sh
                 ${PROJECT_BINARY_DIR}/completion/gyrocal)
set_tests_properties(gyrocal.bash_completion PROPERTIES LABELS unit)
add_test(NAME gyrocal.program_options
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/program_options_test.sh
                 $<TARGET_FILE:gyrocal> $<TARGET_FILE:gyrocald> $<TARGET_FILE:gyrocal-sim>)
set_tests_properties(gyrocal.program_options PROPERTIES LABELS unit)
