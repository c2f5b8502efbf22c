# The laboratory's records across stations (issue 26 items 2-3): the registers and their page
# against a real PostgreSQL each test starts itself in a scratch folder
# (tests/integration/archive/pg_harness.py); exit 77 is a skip with its reason (no
# PostgreSQL server binaries, or no browser). records.registers and records.page read an
# archive generated from formulas (records_fixture.py); records.stations archives two
# gyrocald daemons' journals with gyrocal-archive and asks the registers and the page about
# them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_test(NAME records.registers
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/registers_test.py
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(records.registers PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
gyrocal_test_timeout(120 records.registers)

# In headless Chromium through selenium, which lives in /usr/bin/python3's dist-packages.
add_test(NAME records.page
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/page_test.py
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(records.page PROPERTIES LABELS "integration;browser" SKIP_RETURN_CODE 77)
gyrocal_test_timeout(180 records.page)

# Two gyrocald daemons, four sessions, one gyrocal-archive --once, then the registers, and the
# page's downloads against gyrocal certificate's bytes (selenium: /usr/bin/python3).
add_test(NAME records.stations
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/stations_test.py
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(records.stations PROPERTIES LABELS "integration;browser"
                     SKIP_RETURN_CODE 77)
gyrocal_test_timeout(240 records.stations)
# Chromium or PostgreSQL at work: two of scripts/test's four slots.
set_tests_properties(records.registers records.page records.stations PROPERTIES PROCESSORS 2)
