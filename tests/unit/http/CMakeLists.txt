# The console's routes and its HTTP server over a fake backend (docs/console.md "The web console").
gyrocal_add_test(http_routes_test LABEL unit
    SOURCES routes_test.cpp
    LIBS gyrocal::http nlohmann_json::nlohmann_json)
gyrocal_add_test(http_server_test LABEL unit
    SOURCES http_server_test.cpp
    LIBS gyrocal::http nlohmann_json::nlohmann_json OpenSSL::SSL OpenSSL::Crypto Threads::Threads)
target_include_directories(http_server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
set_source_files_properties(http_server_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
gyrocal_add_test(http_limits_test LABEL unit
    SOURCES http_limits_test.cpp
    LIBS gyrocal::http nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(http_limits_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
set_source_files_properties(http_limits_test.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
