# The full clause 7 campaign run by the procedure runner over the drivers' real protocols
# (Modbus TCP turntable, CAN socketpair gyro, host trigger) against the simulator's servers in
# this process, compared with the same campaign on the in-process sim devices.
gyrocal_add_test(protocol_campaign_test LABEL integration
    SOURCES protocol_campaign_test.cpp
    LIBS gyrocal::runner gyrocal::station gyrocal::report gyrocal::sim_devices
         gyrocal::drivers_modbus gyrocal::drivers_can gyrocal::sim_servers
         nlohmann_json::nlohmann_json)
target_include_directories(protocol_campaign_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
