# Rules over the drivers' sources: no driver writes to the standard streams (issue 10).
gyrocal_add_test(drivers_sources_test LABEL unit
    SOURCES standard_streams_test.cpp)
# The protocol-file driver's format engine and file parser (drivers/stream, issue 28).
gyrocal_add_test(stream_protocol_test LABEL unit
    SOURCES stream_protocol_test.cpp
    LIBS gyrocal::drivers_stream)
target_compile_definitions(stream_protocol_test PRIVATE GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
