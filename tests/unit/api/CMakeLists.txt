add_subdirectory(plugins)
gyrocal_add_test(api_test LABEL unit
    SOURCES
        base64_test.cpp
        clock_test.cpp
        device_log_test.cpp
        diagnostic_test.cpp
        hex_test.cpp
        result_test.cpp
        sha256_test.cpp
        units_test.cpp
        yaml_reader_test.cpp
    LIBS gyrocal::api)
target_include_directories(api_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The wire-protocol codecs, tested on bytes without any I/O.
gyrocal_add_test(protocol_test LABEL unit
    SOURCES
        can_frame_test.cpp
        gyro_can_test.cpp
        line_protocol_test.cpp
        register_map_test.cpp
        sample_sequencer_test.cpp
        serial_gyro_test.cpp
    LIBS gyrocal::api)
target_include_directories(protocol_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

gyrocal_add_test(plugin_registry_test LABEL unit
    SOURCES plugin_registry_test.cpp
    LIBS gyrocal::api)
target_include_directories(plugin_registry_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(plugin_registry_test PRIVATE
    GYROCAL_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test-plugins"
    GYROCAL_OTHER_ABI_STAMP="${GYROCAL_OTHER_ABI_STAMP}")
add_dependencies(plugin_registry_test test_plugin_good test_plugin_wrong_abi test_plugin_no_entry
                 test_plugin_duplicate test_plugin_other_headers)
