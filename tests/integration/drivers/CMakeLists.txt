# The Modbus drivers against the simulator's ModbusServer over Modbus TCP on loopback and RTU
# on a pseudo-terminal, on a VirtualClock shared by the SimStation and the driver; and the
# gyrocal-modbus plugin loaded from the build tree's plugin folder.
gyrocal_add_test(modbus_drivers_test LABEL integration
    SOURCES
        modbus_env_test.cpp
        modbus_plugin_test.cpp
        modbus_turntable_test.cpp
    LIBS gyrocal::drivers_modbus gyrocal::sim_servers Threads::Threads)
target_include_directories(modbus_drivers_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
target_compile_definitions(modbus_drivers_test PRIVATE
    GYROCAL_TEST_PLUGIN_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(modbus_drivers_test gyrocal_plugin_modbus)
