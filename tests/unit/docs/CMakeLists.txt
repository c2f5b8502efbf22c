# The documentation's own tests (issue 29 item 5): the README a newcomer reads stays short and
# every link in README.md and docs/ stays inside the repository; every docs/FILE.md "Section"
# the code cites exists; and every key the manual pages document is a key its parser reads, and
# the other way round (key_census prints the parsers' own closed lists).
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_executable(key_census key_census.cpp)
target_link_libraries(key_census PRIVATE gyrocal::daemon gyrocal::station gyrocal::sim_config
                                         gyrocal::engine gyrocal::archive gyrocal::api
                                         gyrocal_warnings)

foreach(kind gyrocald.yaml station laboratory procedure archive.yaml)
    add_test(NAME docs.man_keys_match_the_parser.${kind}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/man_keys_test.py
                     $<TARGET_FILE:key_census> ${PROJECT_SOURCE_DIR} ${kind})
    set_tests_properties(docs.man_keys_match_the_parser.${kind} PROPERTIES LABELS unit)
    gyrocal_test_timeout(30 docs.man_keys_match_the_parser.${kind})
endforeach()

foreach(check readme_length links_stay_inside citations_resolve)
    add_test(NAME docs.${check}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs_test.py
                     ${PROJECT_SOURCE_DIR} ${check})
    set_tests_properties(docs.${check} PROPERTIES LABELS unit)
    gyrocal_test_timeout(30 docs.${check})
endforeach()
