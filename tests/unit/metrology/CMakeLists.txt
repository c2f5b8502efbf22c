gyrocal_add_test(metrology_test LABEL unit
    SOURCES
        statistics_test.cpp
    LIBS gyrocal::metrology)
