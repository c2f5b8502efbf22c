# gyrocald's configuration file.
gyrocal_add_test(daemon_config_test LABEL unit
    SOURCES config_test.cpp
    LIBS gyrocal::daemon)
target_include_directories(daemon_config_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Its log: the daemon's own lines and its devices' under their names.
gyrocal_add_test(daemon_logging_test LABEL unit
    SOURCES logging_test.cpp
    LIBS gyrocal::daemon spdlog::spdlog)
target_include_directories(daemon_logging_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
