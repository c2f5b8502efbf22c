# gyrocald's configuration file.
gyrocal_add_test(daemon_config_test LABEL unit
    SOURCES config_test.cpp
    LIBS gyrocal::daemon)
target_include_directories(daemon_config_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
