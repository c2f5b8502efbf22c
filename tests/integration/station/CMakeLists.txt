# A whole station assembled from its station file by the plugins (config/sim.yaml: the
# in-process sim devices), exercised as a procedure would.
gyrocal_add_test(station_test LABEL integration
    SOURCES sim_station_devices_test.cpp
    LIBS gyrocal::station gyrocal::sim_physics)
target_compile_definitions(station_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(station_test gyrocal_plugin_sim gyrocal_plugin_modbus gyrocal_plugin_can
                 gyrocal_plugin_serial gyrocal_plugin_trigger)

gyrocal_add_test(run_command_test LABEL integration
    SOURCES run_command_test.cpp device_flags_test.cpp certificate_run_test.cpp
    LIBS gyrocal::cli nlohmann_json::nlohmann_json)
target_include_directories(run_command_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
# GYROCAL_CLI: the program itself, run as a child process where its whole stderr is counted.
target_compile_definitions(run_command_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}"
    GYROCAL_CLI="$<TARGET_FILE:gyrocal>")
add_dependencies(run_command_test gyrocal gyrocal_plugin_sim gyrocal_plugin_modbus
                 gyrocal_plugin_serial)

gyrocal_add_test(runner_test LABEL integration
    SOURCES runner_test.cpp trigger_contract_test.cpp
    LIBS gyrocal::runner gyrocal::station gyrocal::sim_physics)
target_include_directories(runner_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(runner_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(runner_test gyrocal_plugin_sim gyrocal_plugin_trigger)

# The short procedure on the real clock against a separate, decoupled gyrocal-sim, one test
# per device combination (issues 10 and 16): exit 0, the readings and no flag; no timing.
foreach(combination modbus:can modbus:serial line:can line:serial)
    string(REPLACE ":" ";" parts ${combination})
    list(GET parts 0 turntable)
    list(GET parts 1 gyro)
    add_test(NAME real_clock.${turntable}_${gyro}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/real_clock_test.py
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${turntable} ${gyro})
    set_tests_properties(real_clock.${turntable}_${gyro} PROPERTIES LABELS integration)
    gyrocal_test_timeout(120 real_clock.${turntable}_${gyro})
endforeach()
