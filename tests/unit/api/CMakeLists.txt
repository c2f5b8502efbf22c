gyrocal_add_test(api_test LABEL unit
    SOURCES
        clock_test.cpp
        diagnostic_test.cpp
        result_test.cpp
        units_test.cpp
    LIBS gyrocal::api)
