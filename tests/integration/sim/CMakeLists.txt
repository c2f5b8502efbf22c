# Each protocol server against an independent client of its protocol: libmodbus's client API
# (not the project's drivers) for Modbus, raw bytes for the pty and CAN carriers.
gyrocal_add_test(sim_servers_test LABEL integration
    SOURCES
        can_gyro_server_test.cpp
        line_turntable_server_test.cpp
        modbus_server_test.cpp
        replay_server_test.cpp
        serial_gyro_server_test.cpp
        sim_config_test.cpp
    LIBS gyrocal::sim_servers gyrocal::sim_capture PkgConfig::MODBUS)
target_include_directories(sim_servers_test PRIVATE
    ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/unit/sim)

add_test(NAME gyrocal_sim.process_endpoints_mbpoll_signals
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gyrocal_sim_test.sh $<TARGET_FILE:gyrocal-sim>
                 ${PROJECT_SOURCE_DIR}/config/sim.yaml)
set_tests_properties(gyrocal_sim.process_endpoints_mbpoll_signals PROPERTIES
    LABELS integration)
gyrocal_test_timeout(120 gyrocal_sim.process_endpoints_mbpoll_signals)

# Record and replay: gyrocal run against gyrocal-sim --replay of the committed capture.
add_test(NAME gyrocal_sim.replay_committed_capture
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay_test.sh $<TARGET_FILE:gyrocal-sim>
                 $<TARGET_FILE:gyrocal> ${GYROCAL_PLUGIN_BUILD_DIR}
                 ${PROJECT_SOURCE_DIR}/tests/data/captures/k-short)
# A minute of real time (the capture replays at the pace it was recorded): `slow`, and COST so
# that ctest -j starts it early on a fresh clone, which has no timings of an earlier run.
set_tests_properties(gyrocal_sim.replay_committed_capture PROPERTIES
    LABELS "integration;slow"
    COST 500)
gyrocal_test_timeout(180 gyrocal_sim.replay_committed_capture)
