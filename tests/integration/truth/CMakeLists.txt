# Truth recovery (issue 5): clause 7 procedures run with `gyrocal run` on a simulated station
# whose injected errors the tests state, and results.json checked against what those errors
# imply, derived in the tests.
gyrocal_add_test(truth_recovery_test LABEL integration
    SOURCES truth_recovery_test.cpp
    LIBS gyrocal::cli nlohmann_json::nlohmann_json)
target_include_directories(truth_recovery_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(truth_recovery_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(truth_recovery_test gyrocal_plugin_sim)
