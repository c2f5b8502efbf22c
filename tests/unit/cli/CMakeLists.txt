gyrocal_add_test(cli_test LABEL unit
    SOURCES
        analyze_command_test.cpp
    LIBS gyrocal::cli)
