# The web console's tokens file and checks (docs/console.md "Tokens").
gyrocal_add_test(tokens_test LABEL unit
    SOURCES token_store_test.cpp
    LIBS gyrocal::tokens)
target_include_directories(tokens_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
