cmake_minimum_required(VERSION 3.25)
project(gyrocal VERSION 0.3.0 DESCRIPTION "Calibration station for optical gyro goniometers"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(GYROCAL_BUILD_TESTS "Build the unit, integration tests and benchmarks" ON)
option(GYROCAL_WERROR "Treat compiler warnings as errors" OFF)
option(GYROCAL_MANPAGES "Build and install the manual pages (needs scdoc)" ON)
option(GYROCAL_FUZZ "Build the libFuzzer targets of tests/fuzz, and no tests (clang only)" OFF)
set(GYROCAL_SANITIZE "" CACHE STRING
    "Sanitizers for every target and link: address,undefined or thread (empty: none)")

include(GNUInstallDirs)
include(CTest)

# Every dependency is a Debian package (scripts/lib/deps.sh installs them by name).
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus>=3.1.6)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo>=1.16)
# The certificate's fonts' coverage, warned at start (issue 30.5).
pkg_check_modules(FONTCONFIG REQUIRED IMPORTED_TARGET fontconfig)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)
# The issued DCC's XML signature (issue 30 item 3); Debian 12's libxmlsec1 1.2.37.
pkg_check_modules(XMLSEC REQUIRED IMPORTED_TARGET xmlsec1-openssl>=1.2.30)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(SQLite3 REQUIRED)
# gyrocal-archive's PostgreSQL client (issue 26): Debian 12's libpqxx 6.4.
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx>=6.4)
find_package(OpenSSL REQUIRED)  # libcrypto: SHA-256 and base64
find_package(Boost 1.74 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)  # the command line's parser (header-only)
if(GYROCAL_BUILD_TESTS)
    find_package(GTest REQUIRED)
    include(GoogleTest)
    pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)  # the DCC test's XPath
endif()

# Sanitizers apply to every target, plugins and tests included: a plugin built without them
# would hide its own bugs and, under TSan, report races on memory it touches as false ones.
# -fno-sanitize-recover makes UB end the test instead of only printing a line. GCC's
# "undefined" leaves out float-cast-overflow, and this code turns doubles into integers and
# durations throughout (angles, counts, station time), so it is added.
if(GYROCAL_SANITIZE)
    set(_known "^(address,undefined|undefined,address|address|undefined|thread)$")
    if(NOT GYROCAL_SANITIZE MATCHES "${_known}")
        message(FATAL_ERROR "GYROCAL_SANITIZE=${GYROCAL_SANITIZE}: expected address,undefined, "
                            "address, undefined or thread")
    endif()
    # -O1 after the build type's -O2: what the sanitizers' documentation advises (the reports'
    # stacks keep their frames), and it compiles faster.
    add_compile_options(-fsanitize=${GYROCAL_SANITIZE} -fno-omit-frame-pointer -O1)
    if(GYROCAL_SANITIZE MATCHES "undefined")
        add_compile_options(-fsanitize=float-cast-overflow
                            -fno-sanitize-recover=undefined,float-cast-overflow)
        add_link_options(-fsanitize=float-cast-overflow)
    endif()
    add_link_options(-fsanitize=${GYROCAL_SANITIZE})
endif()

include(cmake/Hardening.cmake)

# Warnings are an INTERFACE target linked PRIVATE, so they never leak to consumers.
add_library(gyrocal_warnings INTERFACE)
target_compile_options(gyrocal_warnings INTERFACE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
    -Wold-style-cast -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
    $<$<BOOL:${GYROCAL_WERROR}>:-Werror>)

# A fuzz build instruments every library a target links for libFuzzer's coverage and checks it
# with ASan and UBSan; a UBSan report aborts, so libFuzzer counts it as a crash instead of a
# line it scrolls past. scripts/fuzz configures it in its own folder (build-fuzz).
if(GYROCAL_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "GYROCAL_FUZZ needs clang (scripts/fuzz configures clang++-14)")
    endif()
    set(GYROCAL_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all)
    add_compile_options(-fsanitize=fuzzer-no-link ${GYROCAL_SANITIZERS} -fno-omit-frame-pointer)
    add_link_options(${GYROCAL_SANITIZERS})
endif()

# Plugins land in one folder of the build tree, so tests and the uninstalled programs find them.
set(GYROCAL_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/plugins)
set(GYROCAL_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/gyrocal/plugins)
include(cmake/GyrocalPlugin.cmake)

# Dependency order: drivers/api <- drivers, sim, procedures <- daemon.
add_subdirectory(drivers)
add_subdirectory(sim)
add_subdirectory(procedures)
add_subdirectory(daemon)
# gyrocal-archive: a client of the stations' journals, not a part of the daemon (issue 26).
add_subdirectory(archive)
# The laboratory's registers over the archive and their page (issue 26 items 2-3).
add_subdirectory(records)
add_subdirectory(systemd)
if(GYROCAL_MANPAGES)
    add_subdirectory(man)
endif()

if(GYROCAL_FUZZ)
    add_subdirectory(tests/fuzz)
elseif(GYROCAL_BUILD_TESTS AND BUILD_TESTING)
    add_subdirectory(tests)
endif()

# config/gyrocald.yaml.in is a template; systemd/ installs what it generates to the sysconfdir.
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrocal/config
        PATTERN "*.in" EXCLUDE)
# The DCC schemas (PTB DCC 3.2.1, D-SI 2.1.0, W3C XML Signature) and the catalog that maps
# dcc.xsd's imports to them, so that users validate certificate.xml offline (data/dcc/README.md).
install(FILES data/dcc/dcc.xsd data/dcc/SI_Format.xsd data/dcc/xmldsig-core-schema.xsd
              data/dcc/catalog.xml data/dcc/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrocal/dcc)

include(cmake/Packaging.cmake)
