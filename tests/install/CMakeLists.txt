# The Debian package in a clean Debian 12 root (docs/install.md "Install"). Slow: the package is built
# in its own folder (scripts/package, build-deb/ beside build/), and the root is unpacked and
# the package and its dependencies installed with apt. Labelled `install` so it can be left
# out (`ctest -LE install`) or run alone (`ctest -L install`).
set(GYROCAL_DEB_BUILD ${PROJECT_SOURCE_DIR}/build-deb)
add_test(NAME install.deb.package COMMAND ${PROJECT_SOURCE_DIR}/scripts/package)
set_tests_properties(install.deb.package PROPERTIES
    LABELS "slow;install"
    FIXTURES_SETUP gyrocal_deb
    RESOURCE_LOCK gyrocal_deb_build)
gyrocal_test_timeout(3600 install.deb.package)
set_property(TEST install.deb.package APPEND PROPERTY ENVIRONMENT
             GYROCAL_DEB_BUILD=${GYROCAL_DEB_BUILD})

add_test(NAME install.deb.clean_bookworm_root
         COMMAND sh -c "exec \"$0\" \"$(ls \"$1\"/gyrocal_*.deb)\" \"$2\""
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${GYROCAL_DEB_BUILD}
                 ${PROJECT_VERSION})
set_tests_properties(install.deb.clean_bookworm_root PROPERTIES
    LABELS "slow;install"
    FIXTURES_REQUIRED gyrocal_deb
    RESOURCE_LOCK gyrocal_deb_build
    SKIP_RETURN_CODE 77)
gyrocal_test_timeout(1200 install.deb.clean_bookworm_root)

# lintian on the package: no error and no warning (the overrides in
# packaging/debian/lintian-overrides say why each is overridden).
add_test(NAME install.deb.lintian
         COMMAND sh -c "exec lintian --fail-on error,warning \"$(ls \"$0\"/gyrocal_*.deb)\""
                 ${GYROCAL_DEB_BUILD})
set_tests_properties(install.deb.lintian PROPERTIES
    LABELS "slow;install"
    FIXTURES_REQUIRED gyrocal_deb
    RESOURCE_LOCK gyrocal_deb_build)
gyrocal_test_timeout(300 install.deb.lintian)
