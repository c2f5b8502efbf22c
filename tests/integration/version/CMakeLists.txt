# One version: gyrocal --version and gyrocald's banner against CMake's PROJECT_VERSION.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME version.cli_and_banner_match_project_version
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/version_test.py
                 ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
set_tests_properties(version.cli_and_banner_match_project_version PROPERTIES LABELS integration)
gyrocal_test_timeout(60 version.cli_and_banner_match_project_version)
