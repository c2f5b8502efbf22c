# gyrocal-archive without a server (issue 26 item 1): archive.yaml read once with file:line:col
# errors, and the embedded migrations in their files' order. The copy and the verifier run
# against a real PostgreSQL in tests/integration/archive.
gyrocal_add_test(archive_test LABEL unit
    SOURCES config_test.cpp migrations_test.cpp
    LIBS gyrocal::archive)
target_include_directories(archive_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
