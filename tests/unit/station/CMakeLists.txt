# The station model: one station file, parsed once and checked whole (the sim plugin makes the
# devices of the driver check).
gyrocal_add_test(station_model_test LABEL unit
    SOURCES laboratory_test.cpp station_test.cpp
    LIBS gyrocal::station)
target_include_directories(station_model_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(station_model_test PRIVATE
    GYROCAL_PLUGIN_BUILD_DIR="${GYROCAL_PLUGIN_BUILD_DIR}")
add_dependencies(station_model_test gyrocal_plugin_sim)
