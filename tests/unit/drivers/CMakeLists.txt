# Rules over the drivers' sources: no driver writes to the standard streams (issue 10).
gyrocal_add_test(drivers_sources_test LABEL unit
    SOURCES standard_streams_test.cpp)
