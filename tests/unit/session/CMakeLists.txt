# The session library's pure parts: the suspenders (clause 6.2) and the device statistics.
gyrocal_add_test(session_test LABEL unit
    SOURCES
        device_stats_test.cpp
        suspenders_test.cpp
    LIBS gyrocal::session gyrocal::analysis)
target_include_directories(session_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
