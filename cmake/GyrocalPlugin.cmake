# gyrocal_add_plugin(<name> SOURCES ... [LIBS ...])
# A driver plugin: a MODULE library named gyrocal-<name>.so in the build tree's plugin folder
# (where tests and uninstalled programs look) and installed to lib/gyrocal/plugins.
function(gyrocal_add_plugin name)
    cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
    set(target gyrocal_plugin_${name})
    add_library(${target} MODULE ${ARG_SOURCES})
    set_target_properties(${target} PROPERTIES
        PREFIX ""
        OUTPUT_NAME gyrocal-${name}
        LIBRARY_OUTPUT_DIRECTORY ${GYROCAL_PLUGIN_BUILD_DIR}
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON)
    target_link_libraries(${target} PRIVATE gyrocal::api ${ARG_LIBS} gyrocal_warnings)
    # 0644: dlopen() needs no execute bit, and Debian's policy wants shared objects without it.
    install(TARGETS ${target} LIBRARY DESTINATION ${GYROCAL_PLUGIN_INSTALL_DIR}
            PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
endfunction()
