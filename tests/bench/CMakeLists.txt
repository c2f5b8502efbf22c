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
