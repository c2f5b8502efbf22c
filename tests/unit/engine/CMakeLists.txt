gyrocal_add_test(engine_test LABEL unit
    SOURCES
        expression_test.cpp
        limits_test.cpp
        procedures_test.cpp
        sources_test.cpp
        static_record_test.cpp
        validation_test.cpp
    LIBS gyrocal::engine gyrocal::station)
target_include_directories(engine_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
