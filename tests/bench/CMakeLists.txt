# Benchmarks: plain executables run by hand (not ctest tests: their figures depend on the
# machine). bench_modbus_overhead: modbus-turntable position() against bare libmodbus reads.
add_executable(bench_modbus_overhead bench_modbus_overhead.cpp)
target_link_libraries(bench_modbus_overhead PRIVATE gyrocal::drivers_modbus gyrocal::sim_servers
                                                    PkgConfig::MODBUS gyrocal_warnings)
target_include_directories(bench_modbus_overhead PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit/sim)
target_compile_definitions(bench_modbus_overhead PRIVATE
    GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
