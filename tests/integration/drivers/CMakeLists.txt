# Driver plugins against the simulator over their real protocols.
gyrocal_add_test(serial_drivers_test LABEL integration
    SOURCES
        modem_trigger_test.cpp
        serial_gyro_test.cpp
        serial_plugin_test.cpp
        serial_turntable_test.cpp
    LIBS gyrocal::drivers_serial gyrocal::sim_servers)
target_include_directories(serial_drivers_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
# The plugin test loads gyrocal-serial.so from the build tree's plugin folder.
target_compile_definitions(serial_drivers_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(serial_drivers_test gyrocal_plugin_serial)
