# gyrocal_add_test(<name> LABEL <unit|integration|slow> SOURCES ... LIBS ...)
# One GoogleTest executable per folder-level concern; tests are discovered individually and
# labelled so that `ctest -L unit` is the fast loop.
function(gyrocal_add_test name)
    cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
    if(NOT ARG_LABEL)
        set(ARG_LABEL unit)
    endif()
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main GTest::gmock
                                          gyrocal_warnings)
    target_compile_definitions(${name} PRIVATE
        GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        GYROCAL_PROJECT_VERSION="${PROJECT_VERSION}"
        GYROCAL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
    gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 30)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(fuzz)
