# Sanitized code runs slower (ASan about 2x, TSan 5-15x): every test's ctest timeout, and the
# tests' own waits on the real clock (GYROCAL_TEST_TIME_SCALE, read by the daemon harness and
# the C++ tests' waits), stretch by this factor in a sanitizer's build folder.
if(GYROCAL_SANITIZE STREQUAL "thread")
    set(GYROCAL_TEST_TIME_SCALE 10)
elseif(GYROCAL_SANITIZE)
    set(GYROCAL_TEST_TIME_SCALE 3)
else()
    set(GYROCAL_TEST_TIME_SCALE 1)
endif()

# gyrocal_test_timeout(<seconds> <test>...): the tests' TIMEOUT, and the time scale they run at.
function(gyrocal_test_timeout seconds)
    math(EXPR timeout "${seconds} * ${GYROCAL_TEST_TIME_SCALE}")
    set_tests_properties(${ARGN} PROPERTIES TIMEOUT ${timeout}
                         ENVIRONMENT GYROCAL_TEST_TIME_SCALE=${GYROCAL_TEST_TIME_SCALE})
endfunction()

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
    math(EXPR discovery_timeout "30 * ${GYROCAL_TEST_TIME_SCALE}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT ${discovery_timeout}
                         PROPERTIES LABELS ${ARG_LABEL}
                                    ENVIRONMENT GYROCAL_TEST_TIME_SCALE=${GYROCAL_TEST_TIME_SCALE})
endfunction()

add_subdirectory(unit)

# GCC 12 under -fsanitize=address at -O1 warns that std::regex's NFA states "may be used
# uninitialized" inside libstdc++ (GCC PR 105616, a false positive in code we do not own).
# Only the four test files that use <regex>, and only in the ASan build: the normal build
# keeps the warning for everything.
if(GYROCAL_SANITIZE MATCHES "address")
    foreach(file drivers/standard_streams_test.cpp report/certificate_layout_test.cpp
                 tokens/token_store_test.cpp docs/key_census.cpp)
        get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR}/unit/${file} DIRECTORY)
        set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/unit/${file} DIRECTORY ${folder}
                     APPEND PROPERTY COMPILE_OPTIONS -Wno-maybe-uninitialized)
    endforeach()
endif()
add_subdirectory(integration)
add_subdirectory(bench)
add_subdirectory(fuzz)
add_subdirectory(peers)
add_subdirectory(install)
