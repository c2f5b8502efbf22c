# The Debian package in a clean Debian 12 root (docs/install.md "Install"). The package is made by cpack
# from this build folder's objects, the ones the other tests ran (nothing is compiled twice,
# issue 29 item 6); the root is unpacked and the package and its dependencies installed with
# apt. Labelled `install` so they can be left out (`ctest -LE install`) or run alone
# (`ctest -L install`); `slow` for the clean root.
if(GYROCAL_SANITIZE OR NOT CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    # One test that says why there is no package here, rather than none at all.
    if(GYROCAL_SANITIZE)
        set(_why "a sanitizer build (${GYROCAL_SANITIZE}) makes no package; build/ does")
    else()
        set(_why "this build folder's prefix is ${CMAKE_INSTALL_PREFIX}; the package is made from "
                 "a build configured with -DCMAKE_INSTALL_PREFIX=/usr (scripts/test configures "
                 "build/ so)")
        string(JOIN "" _why ${_why})
    endif()
    add_test(NAME install.deb.package COMMAND sh -c "echo \"SKIP: $0\"; exit 77" "${_why}")
    set_tests_properties(install.deb.package PROPERTIES LABELS install SKIP_RETURN_CODE 77)
    return()
endif()

add_test(NAME install.deb.package
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR})
# COST: ctest -j starts the costliest first, and a fresh clone has no timings of an earlier run
# (Testing/Temporary/CTestCostData.txt): the package and the clean root (minutes, mostly apt
# waiting on the mirror) start at once and run beside the other tests instead of after them.
set_tests_properties(install.deb.package PROPERTIES
    LABELS install
    FIXTURES_SETUP gyrocal_deb
    COST 1000)
gyrocal_test_timeout(300 install.deb.package)

# The clean root and lintian only read the package: they run side by side.
add_test(NAME install.deb.clean_bookworm_root
         COMMAND sh -c "exec \"$0\" \"$(ls \"$1\"/gyrocal_*.deb)\" \"$2\""
                 ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_VERSION})
set_tests_properties(install.deb.clean_bookworm_root PROPERTIES
    LABELS "slow;install"
    FIXTURES_REQUIRED gyrocal_deb
    SKIP_RETURN_CODE 77
    COST 900)
gyrocal_test_timeout(1200 install.deb.clean_bookworm_root)

# lintian on the package: no error and no warning (the overrides in
# packaging/debian/lintian-overrides say why each is overridden).
add_test(NAME install.deb.lintian
         COMMAND sh -c "exec lintian --fail-on error,warning \"$(ls \"$0\"/gyrocal_*.deb)\""
                 ${CMAKE_BINARY_DIR})
set_tests_properties(install.deb.lintian PROPERTIES
    LABELS install
    FIXTURES_REQUIRED gyrocal_deb)
gyrocal_test_timeout(300 install.deb.lintian)
