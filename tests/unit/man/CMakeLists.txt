# Every manual page renders without warnings (man/CMakeLists.txt builds them).
if(GYROCAL_MANPAGES)
    foreach(page IN LISTS GYROCAL_MAN_PAGES)
        add_test(NAME man.renders_without_warnings.${page}
                 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_man_page.sh
                         ${PROJECT_BINARY_DIR}/man/${page})
        set_tests_properties(man.renders_without_warnings.${page} PROPERTIES LABELS unit)
        gyrocal_test_timeout(30 man.renders_without_warnings.${page})
    endforeach()
endif()
