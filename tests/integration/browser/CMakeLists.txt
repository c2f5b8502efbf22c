# Issue 13: the dashboard page in headless Chromium through selenium (Debian's chromium,
# chromium-driver and python3-selenium, which live in /usr/bin/python3's dist-packages). One
# test against the stand-in fake_console.py (the contract of docs/console.md alone), one against
# gyrocald's own HTTP front. Exit 77 is a skip with its reason: no browser (scripts/test installs it).
set(_browser_python /usr/bin/python3)
# The past sessions the daemon test finds one of (issue 25), made by the journal's own API.
add_executable(gyrocal_seed_journal seed_journal.cpp)
target_link_libraries(gyrocal_seed_journal PRIVATE gyrocal::journal)
set(_shots ${CMAKE_CURRENT_BINARY_DIR}/dashboard-screenshots)

add_test(NAME browser.dashboard_fake
         COMMAND ${_browser_python} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py fake
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_shots}/fake)
add_test(NAME browser.dashboard
         COMMAND ${_browser_python} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py daemon
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${_shots}/daemon)
set_tests_properties(browser.dashboard_fake browser.dashboard PROPERTIES
                     LABELS "integration;browser" SKIP_RETURN_CODE 77)
gyrocal_test_timeout(180 browser.dashboard_fake)
# Chromium or PostgreSQL at work: two of scripts/test's four slots.
set_tests_properties(browser.dashboard_fake browser.dashboard PROPERTIES PROCESSORS 2)
# Three passes (desktop, phone, points and abort): about 3 min on a loaded 2-core machine.
gyrocal_test_timeout(420 browser.dashboard)
