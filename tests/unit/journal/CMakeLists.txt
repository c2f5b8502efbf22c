gyrocal_add_test(journal_test LABEL unit
    SOURCES journal_test.cpp chain_test.cpp tombstone_test.cpp signing_test.cpp
            latency_histogram_test.cpp static_chunks_test.cpp find_sessions_test.cpp
    LIBS gyrocal::journal SQLite::SQLite3)
target_include_directories(journal_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
