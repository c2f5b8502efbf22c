# The plugin ABI's stamp (issue 29 item 4): a SHA-256 over the interface headers a plugin and
# its host share, so that a plugin built against other headers is refused at load instead of
# an integer someone must remember to bump. Computed at configure time; every header it read is
# a configure dependency, so editing one re-runs CMake and changes the stamp the registry and
# every plugin are compiled with (plugin.hpp: kPluginAbiStamp).

# gyrocal_abi_stamp(<out-var> ROOTS <header>... INCLUDE_DIRS <dir>... [FILES <out-var>])
# ROOTS: include paths ("gyrocal/api/plugin.hpp"). Every `#include "gyrocal/..."` they make is
# followed, directly or through another header, and resolved against INCLUDE_DIRS in order, as
# the compiler would. The hashed text is, per header in the order of its include path, the path
# and the bytes; then the toolchain and the libraries whose types cross the boundary (yaml-cpp's
# YAML::Node, spdlog's logger), which the headers name but do not contain.
function(gyrocal_abi_stamp out)
    cmake_parse_arguments(ARG "" "FILES" "ROOTS;INCLUDE_DIRS" ${ARGN})
    set(todo ${ARG_ROOTS})
    set(seen "")
    set(files "")
    while(todo)
        list(POP_FRONT todo header)
        if(header IN_LIST seen)
            continue()
        endif()
        list(APPEND seen ${header})
        set(found "")
        foreach(dir IN LISTS ARG_INCLUDE_DIRS)
            if(EXISTS ${dir}/${header})
                set(found ${dir}/${header})
                break()
            endif()
        endforeach()
        if(NOT found)
            # The stamp itself is generated, so it is the one header not found here.
            if(header STREQUAL "gyrocal/api/abi_stamp.hpp")
                continue()
            endif()
            message(FATAL_ERROR "ABI stamp: ${header} is in none of ${ARG_INCLUDE_DIRS}")
        endif()
        list(APPEND files ${found})
        file(STRINGS ${found} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"gyrocal/")
        foreach(line IN LISTS lines)
            string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\".*$" "\\1" inc "${line}")
            list(APPEND todo ${inc})
        endforeach()
    endwhile()
    list(REMOVE_ITEM seen "gyrocal/api/abi_stamp.hpp")
    list(SORT seen)
    set(text "")
    foreach(header IN LISTS seen)
        foreach(dir IN LISTS ARG_INCLUDE_DIRS)
            if(EXISTS ${dir}/${header})
                file(READ ${dir}/${header} content)
                string(APPEND text "== ${header}\n${content}\n")
                break()
            endif()
        endforeach()
    endforeach()
    string(APPEND text "== toolchain ${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} "
                       "C++${CMAKE_CXX_STANDARD} sanitize=${GYROCAL_SANITIZE}\n"
                       "== yaml-cpp ${yaml-cpp_VERSION} spdlog ${spdlog_VERSION}\n")
    string(SHA256 stamp "${text}")
    set(${out} ${stamp} PARENT_SCOPE)
    if(ARG_FILES)
        set(${ARG_FILES} ${files} PARENT_SCOPE)
    endif()
endfunction()

# gyrocal_write_abi_stamp(<stamp> <include-dir>): <include-dir>/gyrocal/api/abi_stamp.hpp from
# drivers/api's template, rewritten only when the stamp changes (no needless rebuilds).
function(gyrocal_write_abi_stamp stamp dir)
    set(GYROCAL_ABI_STAMP ${stamp})
    configure_file(${PROJECT_SOURCE_DIR}/drivers/api/include/gyrocal/api/abi_stamp.hpp.in
                   ${dir}/gyrocal/api/abi_stamp.hpp @ONLY)
endfunction()
