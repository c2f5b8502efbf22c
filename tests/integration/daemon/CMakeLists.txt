# gyrocald end to end: the daemon and the gyrocal CLI as an operator (or a script) runs them,
# against the embedded simulated station.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

function(gyrocal_daemon_test name script)
    add_test(NAME daemon.${name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ARGN})
    set_tests_properties(daemon.${name} PROPERTIES LABELS integration TIMEOUT 600)
endfunction()

gyrocal_daemon_test(kill_9_ten_times_same_certificate kill_test.py 10)
gyrocal_daemon_test(sd_notify_ready_watchdog_stopping notify_test.py)
