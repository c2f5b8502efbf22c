# gyrocald end to end: the daemon and the gyrocal CLI as an operator (or a script) runs them,
# against the embedded simulated station.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

function(gyrocal_daemon_test name script)
    add_test(NAME daemon.${name}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${ARGN})
    set_tests_properties(daemon.${name} PROPERTIES LABELS integration)
    gyrocal_test_timeout(600 daemon.${name})
endfunction()

gyrocal_daemon_test(kill_9_ten_times_same_certificate kill_test.py 10)
gyrocal_daemon_test(sd_notify_ready_watchdog_stopping notify_test.py)

# One file per theme, each well under a minute of wall time.
gyrocal_daemon_test(cli_flow cli_flow_test.py)
gyrocal_daemon_test(bad_requests bad_requests_test.py)
gyrocal_daemon_test(suspenders suspenders_test.py)
# Issue 24 items 1-3: redo only what is needed, resume on the cause, a status that never lies.
foreach(check excursion link)
    gyrocal_daemon_test(night.${check} night_test.py ${check})
    gyrocal_test_timeout(300 daemon.night.${check})
endforeach()
# Issue 24 item 6: the night rehearsal, the full campaign with three cables pulled, an
# excursion and a kill -9, against an undisturbed run (two campaigns at 1500x).
gyrocal_daemon_test(night.rehearsal rehearsal_test.py)
gyrocal_test_timeout(300 daemon.night.rehearsal)
# Issue 24 item 5: gyrocal preflight, each failure in its line, a pass after the soak.
gyrocal_daemon_test(preflight preflight_test.py)
gyrocal_test_timeout(180 daemon.preflight)
gyrocal_daemon_test(lifecycle lifecycle_test.py)
gyrocal_daemon_test(station station_test.py)
gyrocal_daemon_test(verify verify_test.py)
gyrocal_daemon_test(issue issue_test.py)
gyrocal_daemon_test(tokens tokens_test.py)
gyrocal_test_timeout(60 daemon.cli_flow daemon.bad_requests daemon.suspenders daemon.lifecycle
                     daemon.station daemon.verify daemon.issue daemon.tokens)

gyrocal_daemon_test(single_instance single_instance_test.py)

# Issue 27 items 1, 2, 4, 5: allan.yaml in virtual time, killed mid-record (N and B recovered, the
# certificate's plot, the DCC), then a second station whose K the same record resolves.
gyrocal_daemon_test(allan_static_record allan_test.py)
gyrocal_test_timeout(300 daemon.allan_static_record)

# Issue 14: a hostile or careless client, one check per test.
foreach(check numbers names descriptors idle amplification abort_race journal_deleted
              journal_read_only disk_full compile_off_loop)
    gyrocal_daemon_test(hostile.${check} hostile_test.py ${check})
    gyrocal_test_timeout(120 daemon.hostile.${check})
endforeach()

# Issue 30 items 4, 9, 10, 11: the record is enough to issue and to reanalyse a session.
foreach(check snapshot incomplete disk_full identity)
    gyrocal_daemon_test(records.${check} records_test.py ${check})
    gyrocal_test_timeout(180 daemon.records.${check})
endforeach()

# Issue 13: the alerts by webhook to a receiver on 127.0.0.1. `flapping` takes a real minute:
# the rate limit's window is one.
foreach(check three_losses flapping)
    gyrocal_daemon_test(alerts.${check} alerts_test.py ${check})
    gyrocal_test_timeout(150 daemon.alerts.${check})
endforeach()

# Issue 13: the web console over HTTP and HTTPS against the socket's answers.
foreach(mode plain tls)
    gyrocal_daemon_test(http.${mode} http_test.py ${mode})
    gyrocal_test_timeout(300 daemon.http.${mode})
endforeach()
