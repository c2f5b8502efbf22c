# Debian's hardening flags, the ones `DEB_BUILD_MAINT_OPTIONS=hardening=+all dpkg-buildflags`
# gives on bookworm amd64 (PIE is GCC's default there). Every build folder compiles with them,
# so the build that runs the tests is the build the Debian package is made from
# (cmake/Packaging.cmake, tests/install) and no second build with other flags is needed
# (issue 29 item 6). Sanitizer and fuzz builds leave them out: ASan intercepts the functions
# _FORTIFY_SOURCE replaces, and those folders make no package.
option(GYROCAL_HARDENING "Build with Debian's hardening flags (dpkg-buildflags hardening=+all)"
       ON)
if(GYROCAL_HARDENING AND NOT GYROCAL_SANITIZE AND NOT GYROCAL_FUZZ)
    # glibc's fortified functions need the optimiser; at -O0 features.h warns, which -Werror
    # would make an error.
    add_compile_options(-fstack-protector-strong -Wformat -Werror=format-security -Wdate-time
                        $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-D_FORTIFY_SOURCE=2>)
    add_link_options(LINKER:-z,relro LINKER:-z,now)
endif()
