# Benchmarks: executables that measure and print, not ctest tests (a timing is not a verdict
# a loaded CI machine should give). Run them from the build tree: tests/bench/<name>.
add_executable(bench_can_ingest bench_can_ingest.cpp)
target_link_libraries(bench_can_ingest PRIVATE gyrocal::drivers_can Threads::Threads
                                               gyrocal_warnings)
