# The Appendix B catalogue and the result value's statements (issue 23.1/23.2).
gyrocal_add_test(results_test LABEL unit
    SOURCES
        catalogue_test.cpp
        result_set_test.cpp
    LIBS gyrocal::results)
