# Benchmarks: executables that measure and print, not ctest tests (a timing is not a verdict
# a loaded CI machine should give). Run them from the build tree: tests/bench/<name>. Each
# prints its figures as ratios or rates measured in one run.

# CAN sample ingest over the socketpair carrier (target >= 200,000 frames/s, no loss).
add_executable(bench_can_ingest bench_can_ingest.cpp)
target_link_libraries(bench_can_ingest PRIVATE gyrocal::drivers_can Threads::Threads
                                               gyrocal_warnings)

# modbus-turntable position() against bare libmodbus reads of the same server (target <= 1.2).
add_executable(bench_modbus_overhead bench_modbus_overhead.cpp)
target_link_libraries(bench_modbus_overhead PRIVATE gyrocal::drivers_modbus gyrocal::sim_servers
                                                    PkgConfig::MODBUS gyrocal_warnings)
target_include_directories(bench_modbus_overhead PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
target_compile_definitions(bench_modbus_overhead PRIVATE
    GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The full clause 7 campaign by the runner in virtual time, in-process and over the drivers'
# real protocols: station time / wall time (target >= 5,000x over real protocols) and station
# time / the spec's minimum (target <= 1.10).
add_executable(bench_campaign bench_campaign.cpp)
target_link_libraries(bench_campaign PRIVATE gyrocal::runner gyrocal::station gyrocal::report
                                             gyrocal::sim_devices gyrocal::drivers_modbus
                                             gyrocal::drivers_can
                                             gyrocal::sim_servers
                                             nlohmann_json::nlohmann_json gyrocal_warnings)
target_include_directories(bench_campaign PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_campaign PRIVATE GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# gyrocald's footprint, the real daemon on the simulated station: idle RSS (target <= 20 MB),
# idle CPU (target <= 0.1 % of one core) and RSS growth from one full campaign to the next
# (target: none, within 1 MB of allocator noise). A Python program, generated here with the
# build and source folders filled in; the bench_daemon target builds what it starts.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
configure_file(bench_daemon.py ${CMAKE_CURRENT_BINARY_DIR}/bench_daemon @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
add_custom_target(bench_daemon ALL)
add_dependencies(bench_daemon gyrocald gyrocal gyrocal_plugin_sim)

# The short procedure (tests/data/real-clock/short.yaml: three moves, three readings) by
# `gyrocal run` on the real clock against a separate, decoupled gyrocal-sim, for the four
# turntable + gyro combinations: wall time / the dry run's estimate (target <= 1.05). A Python
# program generated like bench_daemon; the bench_real_clock target builds what it starts.
configure_file(bench_real_clock.py ${CMAKE_CURRENT_BINARY_DIR}/bench_real_clock @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
add_custom_target(bench_real_clock ALL)
add_dependencies(bench_real_clock gyrocal gyrocal-sim gyrocal_plugin_modbus gyrocal_plugin_can
                 gyrocal_plugin_serial gyrocal_plugin_trigger)

# The web console (issue 13), the real daemon with `http: {listen: 127.0.0.1:0}` on the
# simulated station: idle RSS with HTTP on, after start-up and after the dashboard page,
# /metrics and the API's GETs (target <= 20 MB), and the delay from a reading's commit in the
# journal (its host_time; cross-checked by polling the journal read-only) to its `reading`
# event at an SSE client, with 1 and with 8 clients (target p99 <= 1 s). A Python program
# generated like bench_daemon; the bench_console target builds what it starts.
configure_file(bench_console.py ${CMAKE_CURRENT_BINARY_DIR}/bench_console @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
add_custom_target(bench_console ALL)
add_dependencies(bench_console gyrocald gyrocal gyrocal_plugin_sim)

# The Allan-deviation analysis (issue 27) of a synthetic 10⁷-sample static record: time and
# time / target (target <= 1: 10⁷ samples in 2 s), and the coefficients it recovers.
add_executable(bench_allan bench_allan.cpp)
target_link_libraries(bench_allan PRIVATE gyrocal::metrology gyrocal_warnings)

# The laboratory's registers (issue 26 item 4) over ten stations' worth of archive: 10 × 500
# sessions of 249 readings loaded into a scratch PostgreSQL with generate_series from one
# template session, then each register's p99 over repeated runs (target <= 100 ms), through
# the registers library itself (bench_records_queries). A Python program generated like
# bench_daemon; the bench_records target builds what it starts.
add_executable(bench_records_queries bench_records_queries.cpp)
target_link_libraries(bench_records_queries PRIVATE gyrocal::records gyrocal_warnings)
configure_file(bench_records.py ${CMAKE_CURRENT_BINARY_DIR}/bench_records @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                                WORLD_READ WORLD_EXECUTE)
add_custom_target(bench_records ALL)
add_dependencies(bench_records bench_records_queries gyrocal gyrocald gyrocal-archive gyrocal_plugin_sim)
