gyrocal_add_test(control_protocol_test LABEL unit
    SOURCES
        banner_test.cpp
        line_assembler_test.cpp
        reply_test.cpp
        request_test.cpp
        text_test.cpp
    LIBS gyrocal::control_protocol)
