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

# The start policy (issue 29): each rule of `start` without a socket, a journal or a device;
# the watchdog's ping policy on times the test gives.
gyrocal_add_test(daemon_policy_test LABEL unit
    SOURCES start_policy_test.cpp watchdog_test.cpp
    LIBS gyrocal::daemon)
target_include_directories(daemon_policy_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
