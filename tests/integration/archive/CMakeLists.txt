# gyrocal-archive against a scratch PostgreSQL server the test starts itself (issue 26 item 1):
# two daemons' campaigns archived through 20 kill -9 and two server restarts. pg_harness.py is
# the scratch server, shared with the records' tests. Skipped (exit 77) where Debian's
# postgresql is not installed.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME archive.kill_restart_verify
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/archive_test.py
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} 20)
set_tests_properties(archive.kill_restart_verify PROPERTIES LABELS integration
                     SKIP_RETURN_CODE 77)
gyrocal_test_timeout(180 archive.kill_restart_verify)
# Chromium or PostgreSQL at work: two of scripts/test's four slots.
set_tests_properties(archive.kill_restart_verify PROPERTIES PROCESSORS 2)
