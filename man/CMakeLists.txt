# The manual pages, one scdoc source each (NAME.SECTION.scd): rendered to roff in the build
# tree (build/man/NAME.SECTION, what tests/unit/man checks) and compressed with gzip -9n, as
# Debian wants them, for the install to ${CMAKE_INSTALL_MANDIR}/manSECTION.
find_program(GYROCAL_SCDOC scdoc)
find_program(GYROCAL_GZIP gzip REQUIRED)
if(NOT GYROCAL_SCDOC)
    message(FATAL_ERROR "scdoc not found: the manual pages need it (Debian package scdoc), "
                        "or configure with -DGYROCAL_MANPAGES=OFF")
endif()

# scdoc dates the page from SOURCE_DATE_EPOCH: the last commit that changed man/, so the pages
# (and the package) come out the same from the same sources.
set(_epoch "")
find_package(Git QUIET)
if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} log -1 --format=%ct -- .
                    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                    OUTPUT_VARIABLE _epoch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT _epoch)
    string(TIMESTAMP _epoch "%s" UTC)
endif()

set(GYROCAL_MAN_PAGES gyrocal.1 gyrocal-records.1 gyrocal-sim.1 gyrocald.8 gyrocal-archive.8
    gyrocald.yaml.5 gyrocal-station.5 gyrocal-procedure.5 gyrocal-protocol.5)
set(_rendered "")
foreach(page IN LISTS GYROCAL_MAN_PAGES)
    string(REGEX MATCH "[0-9]$" section "${page}")
    set(src ${CMAKE_CURRENT_SOURCE_DIR}/${page}.scd)
    set(out ${CMAKE_CURRENT_BINARY_DIR}/${page})
    add_custom_command(OUTPUT ${out} ${out}.gz
        COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=${_epoch}
                sh -c "\"${GYROCAL_SCDOC}\" < \"${src}\" > \"${out}.tmp\""
        COMMAND ${CMAKE_COMMAND} -E rename ${out}.tmp ${out}
        COMMAND sh -c "\"${GYROCAL_GZIP}\" -9nc \"${out}\" > \"${out}.gz\""
        DEPENDS ${src}
        COMMENT "Rendering the manual page ${page}"
        VERBATIM)
    list(APPEND _rendered ${out} ${out}.gz)
    install(FILES ${out}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
endforeach()
add_custom_target(gyrocal_man_pages ALL DEPENDS ${_rendered})
set(GYROCAL_MAN_PAGES ${GYROCAL_MAN_PAGES} PARENT_SCOPE)
