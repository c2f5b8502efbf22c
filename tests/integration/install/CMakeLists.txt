add_test(NAME install.plugins_found_in_the_installed_directory
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_INSTALL_LIBDIR})
set_tests_properties(install.plugins_found_in_the_installed_directory PROPERTIES
    LABELS integration)
gyrocal_test_timeout(120 install.plugins_found_in_the_installed_directory)
