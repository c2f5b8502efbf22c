gyrocal_add_test(analysis_test LABEL unit
    SOURCES
        raw_csv_test.cpp
    LIBS gyrocal::analysis)
