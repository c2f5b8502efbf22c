# Each driver against the simulator over its real protocol, the simulator and the driver on one
# VirtualClock; plugins loaded from the build tree's plugin folder.
gyrocal_add_test(serial_drivers_test LABEL integration
    SOURCES
        modem_trigger_test.cpp
        serial_gyro_sequencing_test.cpp
        serial_gyro_test.cpp
        serial_plugin_test.cpp
        serial_turntable_hangup_test.cpp
        serial_turntable_test.cpp
    LIBS gyrocal::drivers_serial gyrocal::drivers_stream gyrocal::sim_servers)
target_include_directories(serial_drivers_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
# The line-protocol cases run with the native driver and with stream-turntable on this file.
target_compile_definitions(serial_drivers_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}"
    GYROCAL_LINE_PROTOCOL_FILE="${PROJECT_SOURCE_DIR}/config/protocols/line-turntable.yaml")
add_dependencies(serial_drivers_test gyrocal_plugin_serial)

gyrocal_add_test(drivers_can_test LABEL integration
    SOURCES socketcan_gyro_test.cpp can_gyro_sequencing_test.cpp can_gyro_stream_test.cpp
            can_plugin_test.cpp
    LIBS gyrocal::drivers_can gyrocal::sim_servers)
gyrocal_add_test(drivers_trigger_test LABEL integration
    SOURCES host_trigger_test.cpp
    LIBS gyrocal::drivers_can gyrocal::sim_servers)
foreach(t drivers_can_test drivers_trigger_test)
    target_include_directories(${t} PRIVATE
        ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/unit/sim)
    target_compile_definitions(${t} PRIVATE GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
    add_dependencies(${t} gyrocal_plugin_can gyrocal_plugin_trigger)
endforeach()

# The Modbus drivers against the simulator's ModbusServer over Modbus TCP on loopback and RTU
# on a pseudo-terminal, on a VirtualClock shared by the SimStation and the driver; and the
# gyrocal-modbus plugin loaded from the build tree's plugin folder.
gyrocal_add_test(modbus_drivers_test LABEL integration
    SOURCES
        modbus_env_test.cpp
        modbus_plugin_test.cpp
        modbus_round_trip_test.cpp
        modbus_turntable_test.cpp
    LIBS gyrocal::drivers_modbus gyrocal::sim_servers Threads::Threads)
target_include_directories(modbus_drivers_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
target_compile_definitions(modbus_drivers_test PRIVATE
    GYROCAL_TEST_PLUGIN_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(modbus_drivers_test gyrocal_plugin_modbus gyrocal_plugin_serial)
