# The dependency rule of docs/layout.md "Layout": drivers/api <- drivers/*, sim/*, procedures/* <-
# daemon/*, so nothing in drivers/ knows sim/; and the in-process sim plugin links the physics
# and the sim: section's parser, not the protocol servers and libmodbus.
#
# What the targets link is read here, at configure time, when every target exists: each
# library a target links, followed through the libraries it links (a static library's PRIVATE
# dependencies too, since they reach the final link), written one target a line to a file that
# layering_test.sh judges. The linked .so alone cannot tell: without a sanitizer GCC links with
# --as-needed, which drops a library the plugin names but never calls.

# gyrocal_link_closure(<target> <out-var>): the targets and libraries <target> links, directly
# or through others, aliases resolved to the names they stand for.
function(gyrocal_link_closure target out)
    set(todo ${target})
    set(seen "")
    while(todo)
        list(POP_FRONT todo item)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
        if(item MATCHES "^::@" OR item STREQUAL "")  # CMake's directory markers
            continue()
        endif()
        if(TARGET ${item})
            get_target_property(aliased ${item} ALIASED_TARGET)
            if(aliased)
                set(item ${aliased})
            endif()
        endif()
        if(item IN_LIST seen)
            continue()
        endif()
        list(APPEND seen ${item})
        if(TARGET ${item})
            foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
                get_target_property(libs ${item} ${property})
                if(libs)
                    list(APPEND todo ${libs})
                endif()
            endforeach()
        endif()
    endwhile()
    list(REMOVE_ITEM seen ${target})
    set(${out} ${seen} PARENT_SCOPE)
endfunction()

# gyrocal_targets_under(<dir> <out-var>): the targets defined in <dir> and its subdirectories.
function(gyrocal_targets_under dir out)
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(sub IN LISTS subdirs)
        gyrocal_targets_under(${sub} sub_targets)
        list(APPEND targets ${sub_targets})
    endforeach()
    set(${out} ${targets} PARENT_SCOPE)
endfunction()

# "<target> <linked> <linked>...", one line each: the drivers' targets, then the sim plugin.
gyrocal_targets_under(${PROJECT_SOURCE_DIR}/drivers driver_targets)
set(links_text "")
foreach(target IN LISTS driver_targets)
    gyrocal_link_closure(${target} closure)
    list(JOIN closure " " closure)
    string(APPEND links_text "drivers ${target} ${closure}\n")
endforeach()
gyrocal_link_closure(gyrocal_plugin_sim closure)
list(JOIN closure " " closure)
string(APPEND links_text "plugin gyrocal_plugin_sim ${closure}\n")
# The libraries that link the base alone (issue 29 item 3: metrology uses units and pointing,
# and inherits neither the device ABI nor spdlog nor libdl).
foreach(target gyrocal_metrology gyrocal_analysis gyrocal_engine gyrocal_control_protocol
               gyrocal_tokens)
    gyrocal_link_closure(${target} closure)
    list(JOIN closure " " closure)
    string(APPEND links_text "base ${target} ${closure}\n")
endforeach()
set(links_file ${CMAKE_CURRENT_BINARY_DIR}/links.txt)
file(WRITE ${links_file} "${links_text}")

# The include graph of every library folder against the table of allowed edges, and the test
# of that test: a copy with one wrong include added must fail, naming the file, the include and
# the rule.
set(table ${CMAKE_CURRENT_SOURCE_DIR}/allowed_edges.txt)
add_test(NAME layering.includes_follow_the_table
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_edges.sh ${PROJECT_SOURCE_DIR} ${table})
add_test(NAME layering.checker_fails_on_a_wrong_include
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_edges_test.sh ${PROJECT_SOURCE_DIR} ${table})

set(script ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh)
add_test(NAME layering.drivers_link_no_sim_target
         COMMAND ${script} targets ${PROJECT_SOURCE_DIR} ${links_file})
add_test(NAME layering.base_users_link_no_device_abi
         COMMAND ${script} base ${links_file})
add_test(NAME layering.sim_plugin_links_no_libmodbus
         COMMAND ${script} plugin ${links_file} $<TARGET_FILE:gyrocal_plugin_sim>)
set_tests_properties(layering.includes_follow_the_table
                     layering.checker_fails_on_a_wrong_include
                     layering.drivers_link_no_sim_target
                     layering.base_users_link_no_device_abi
                     layering.sim_plugin_links_no_libmodbus
                     PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
