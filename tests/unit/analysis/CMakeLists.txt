gyrocal_add_test(analysis_test LABEL unit
    SOURCES
        analyze_test.cpp
        monte_carlo_seed_test.cpp
        plausibility_test.cpp
        result_set_test.cpp
        raw_csv_test.cpp
        station_inputs_test.cpp
    LIBS gyrocal::analysis)
target_include_directories(analysis_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
