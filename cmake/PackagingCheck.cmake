# Read by cpack (CPACK_PROJECT_CONFIG_FILE): the Debian package's maintainer scripts, unit and
# conffiles name /usr and /etc, so a build folder for another prefix makes no package.
if(CPACK_GENERATOR STREQUAL "DEB")
    if(NOT CPACK_PACKAGING_INSTALL_PREFIX STREQUAL "/usr" OR
       NOT CPACK_GYROCAL_SYSCONFDIR STREQUAL "/etc/gyrocal")
        message(FATAL_ERROR
            "the Debian package needs a build folder configured with "
            "-DCMAKE_INSTALL_PREFIX=/usr and the sysconfdir /etc (this one: prefix "
            "${CPACK_PACKAGING_INSTALL_PREFIX}, configuration in ${CPACK_GYROCAL_SYSCONFDIR}); "
            "scripts/test and scripts/package configure build/ so")
    endif()
endif()
