# The real drivers (modbus-turntable, serial-turntable, socketcan-gyro on the unix carrier,
# serial-gyro, host-trigger) through `gyrocal run` against an independent device peer written
# from the README's protocol contract alone, now docs/protocols.md (peer_station.py, Python
# stdlib). One test a case;
# each starts its own peer, runs a three-reading K procedure on the real clock and bounds every
# wait. `peer_test.py BUILD SOURCE all` runs them all by hand.
set(GYROCAL_PEER_CASES
    clean_modbus_can clean_modbus_serial clean_line_can clean_line_serial
    retry_can_dropped_frame retry_serial_dropped_frame retry_serial_bad_crc
    retry_can_sequence_mismatch
    fault_gyro_bit_can fault_gyro_bit_serial fault_table_pos_status fault_table_faulted
    fault_table_modbus_latch_status
    counter16_can_360 counter16_serial_360 counter32_wrap_can counter32_wrap_serial
    hangup_line_turntable hangup_serial_gyro
    hangup_line_trg hangup_line_trg_lost can_stream_1000 can_stream_1000_every_connect
    modbus_latency_150 modbus_latency_150_settle_2s modbus_latency_150_no_fifo
    modbus_latency_150_no_fc23 bounce_modbus_no_settle bounce_line_no_settle)

foreach(case ${GYROCAL_PEER_CASES})
    add_test(NAME peers.${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_test.py
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(peers.${case} PROPERTIES LABELS integration)
    # A case takes 3-25 s of wall time; its own gyrocal run is killed at 90 s (scaled).
    gyrocal_test_timeout(120 peers.${case})
endforeach()

# The line cases again with stream-turntable and config/protocols/line-turntable.yaml (issue
# 28.2), named <case>@stream: every case the native serial-turntable passes above (13-15 s of
# wall time each; the table's fault 3 s).
foreach(case clean_line_can clean_line_serial fault_table_pos_status fault_table_faulted
             hangup_line_turntable hangup_line_trg hangup_line_trg_lost bounce_line_no_settle)
    add_test(NAME peers.${case}@stream
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_test.py
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${case}@stream)
    set_tests_properties(peers.${case}@stream PROPERTIES LABELS integration)
    gyrocal_test_timeout(120 peers.${case}@stream)
endforeach()

# stream-turntable with config/protocols/pi-gcs2.yaml (TCP) and newport-smc100.yaml (pty)
# against the vendor peers (issue 28, vendor_test.py): real-clock/short.yaml within 1.05 x of
# its plan (13 s each), a following error mid-move with the controller's text (4 s each), and
# `gyrocal probe` with the right and a wrong file (3 s each).
foreach(case pi_tcp_short smc100_pty_short pi_following_error smc100_following_error
             pi_probe smc100_probe)
    add_test(NAME peers.vendor.${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/vendor_test.py
                     ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${case})
    set_tests_properties(peers.vendor.${case} PROPERTIES LABELS integration)
    gyrocal_test_timeout(120 peers.vendor.${case})
endforeach()

# The peer's own fault modes (issue 24), each checked by a client of the self-test's own (a pty
# reader, a CAN socket, a Modbus TCP client), not gyrocal's drivers: about 35 s of wall time.
add_test(NAME peers.self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_self_test.py)
set_tests_properties(peers.self_test PROPERTIES LABELS integration)
gyrocal_test_timeout(120 peers.self_test)

# The vendor controller peers (PI GCS 2.0, Newport SMC100; tests/peers/VENDORS.md), each
# command, move and fault checked by clients of the self-test's own: about 25 s of wall time.
add_test(NAME peers.vendor_self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_vendor_self_test.py)
set_tests_properties(peers.vendor_self_test PROPERTIES LABELS integration)
gyrocal_test_timeout(120 peers.vendor_self_test)
