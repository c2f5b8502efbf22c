# The Debian package: `cpack -G DEB` in a build folder configured with
# -DCMAKE_INSTALL_PREFIX=/usr (scripts/lib/common.sh configures build/ so, and the sysconfdir
# keeps its default relative `etc`, which is /etc for that prefix) makes
# gyrocal_<version>-<revision>_<arch>.deb from the objects that build already has: the
# programs, the plugins in the multiarch plugin folder (GNUInstallDirs' libdir for prefix
# /usr), the unit, sysusers.d and tmpfiles.d, the configuration as conffiles, the procedures,
# the manual pages, the copyright and the changelog. The same build runs the tests, so the
# package holds the binaries they ran, built with Debian's hardening flags
# (cmake/Hardening.cmake). Dependencies come from dpkg-shlibdeps. The maintainer scripts are
# packaging/debian/{postinst,prerm,postrm}. Tests, benchmarks and fuzz targets have no
# install() rule, so they are never in it.

set(GYROCAL_DEB_REVISION 1 CACHE STRING "The Debian revision of the package (the -N)")
set(GYROCAL_DEB_MAINTAINER "gyrocal maintainers <maintainers@users.noreply.gyrocal.example>"
    CACHE STRING "The package's Maintainer field")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gyrocal)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "${GYROCAL_DEB_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "calibration station for optical gyro goniometers")
set(CPACK_PACKAGE_DESCRIPTION
"gyrocal calibrates ring-laser and fibre-optic gyro angle instruments on a
precision low-speed turntable after clause 7 of the JJF calibration
specification for optical gyro goniometers: the scale factor, its linearity,
the zero drift, the angular position deviation with its Appendix A
uncertainty, repeatability, rate and pointing consistency, and a PDF
certificate.

The package holds the command line (gyrocal), the daemon (gyrocald) with its
hardened systemd unit and SQLite journal for crash resume, the simulated
station (gyrocal-sim), driver plugins for Modbus, serial and CAN devices, and
the clause 7 procedures.")
# The install rules name /etc absolutely (CMAKE_INSTALL_SYSCONFDIR=/etc), which CPack stages
# only through DESTDIR.
set(CPACK_SET_DESTDIR ON)
set(CPACK_PACKAGING_INSTALL_PREFIX "${CMAKE_INSTALL_PREFIX}")
set(CPACK_STRIP_FILES ON)

set(CPACK_DEBIAN_PACKAGE_RELEASE ${GYROCAL_DEB_REVISION})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${GYROCAL_DEB_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Beyond the libraries: the postinst's adduser where systemd-sysusers is missing, and the
# certificate's fonts (cairo finds them through fontconfig): DejaVu Sans for the Latin text,
# Noto Sans CJK for the Chinese labels, without which they would print as empty boxes.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, fonts-dejavu-core, fonts-noto-cjk")
# libxml2-utils: xmllint, to validate certificate.xml against the installed DCC schemas; xmlsec1:
# to check its XML signature with the tool (gyrocal verify --dcc needs only the library).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "systemd, mbpoll, libxml2-utils, xmlsec1")

# conffiles: every file the package puts in /etc, so an administrator's edit survives an
# upgrade and purge removes them. The sysconfdir by the rule systemd/ installs with.
include(${PROJECT_SOURCE_DIR}/systemd/GyrocalInstalledFiles.cmake)
gyrocal_full_sysconfdir(_gyrocal_etc "${CMAKE_INSTALL_SYSCONFDIR}")
set(_gyrocal_etc "${_gyrocal_etc}/gyrocal")
file(GLOB _gyrocal_protocols RELATIVE ${PROJECT_SOURCE_DIR}/config/protocols
     CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/protocols/*.yaml)
list(SORT _gyrocal_protocols)
set(_gyrocal_conffiles "${_gyrocal_etc}/gyrocald.yaml\n${_gyrocal_etc}/stations/sim.yaml\n")
foreach(f IN LISTS _gyrocal_protocols)
    string(APPEND _gyrocal_conffiles "${_gyrocal_etc}/stations/protocols/${f}\n")
endforeach()
set(_gyrocal_control ${PROJECT_BINARY_DIR}/packaging/debian)
file(CONFIGURE OUTPUT ${_gyrocal_control}/conffiles CONTENT "${_gyrocal_conffiles}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/packaging/debian/postinst
    ${PROJECT_SOURCE_DIR}/packaging/debian/prerm
    ${PROJECT_SOURCE_DIR}/packaging/debian/postrm
    ${_gyrocal_control}/conffiles)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)

# /usr/share/doc/gyrocal: the copyright, and changelog.Debian.gz (gzip -9n: no name, no time,
# so the same sources give the same bytes), dated by the last commit.
set(GYROCAL_DEB_VERSION "${PROJECT_VERSION}-${GYROCAL_DEB_REVISION}")
set(_gyrocal_epoch "")
find_package(Git QUIET)
if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} log -1 --format=%ct
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE _gyrocal_epoch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT _gyrocal_epoch)
    string(TIMESTAMP _gyrocal_epoch "%s" UTC)
endif()
execute_process(COMMAND date -u -R -d "@${_gyrocal_epoch}"
                OUTPUT_VARIABLE GYROCAL_DEB_DATE OUTPUT_STRIP_TRAILING_WHITESPACE)
configure_file(${PROJECT_SOURCE_DIR}/packaging/debian/changelog.in
               ${_gyrocal_control}/changelog.Debian @ONLY)
add_custom_command(OUTPUT ${_gyrocal_control}/changelog.Debian.gz
    COMMAND sh -c "gzip -9nc changelog.Debian > changelog.Debian.gz"
    WORKING_DIRECTORY ${_gyrocal_control}
    DEPENDS ${_gyrocal_control}/changelog.Debian
    VERBATIM)
add_custom_target(gyrocal_deb_changelog ALL DEPENDS ${_gyrocal_control}/changelog.Debian.gz)
install(FILES ${PROJECT_SOURCE_DIR}/packaging/debian/copyright
              ${_gyrocal_control}/changelog.Debian.gz
        DESTINATION ${CMAKE_INSTALL_DOCDIR})

# lintian's overrides, each with its reason.
install(FILES ${PROJECT_SOURCE_DIR}/packaging/debian/lintian-overrides
        DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides RENAME gyrocal)

# cpack refuses a package for another prefix: the maintainer scripts and the unit name /usr
# and /etc.
set(CPACK_GYROCAL_SYSCONFDIR "${_gyrocal_etc}")
set(CPACK_PROJECT_CONFIG_FILE ${PROJECT_SOURCE_DIR}/cmake/PackagingCheck.cmake)

include(CPack)

# `cmake --build build --target package-deb`: the .deb of this build folder.
add_custom_target(package-deb
    COMMAND ${CMAKE_CPACK_COMMAND} -G DEB --config ${PROJECT_BINARY_DIR}/CPackConfig.cmake
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    COMMENT "Making the Debian package"
    VERBATIM)
