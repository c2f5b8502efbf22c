# gyrocald's and gyrocal-archive's systemd integration, checked on an install into a temporary prefix in this build
# folder. The install is a CTest fixture: `ctest -R systemd.unit_exposure` installs first by
# itself, and the prefix is removed after the last check.
set(_args ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/prefix
          ${CMAKE_INSTALL_BINDIR} ${CMAKE_INSTALL_SBINDIR} ${CMAKE_INSTALL_LIBDIR}
          ${CMAKE_INSTALL_SYSCONFDIR} ${CMAKE_INSTALL_DATADIR}
          ${GYROCAL_SYSTEMD_UNITDIR} ${GYROCAL_SYSUSERSDIR} ${GYROCAL_TMPFILESDIR})
set(_script ${CMAKE_CURRENT_SOURCE_DIR}/systemd_test.sh)

# name -> the script's check. every_file_installed and unit_passes_verify need sbin/gyrocald,
# installed by daemon/gyrocald; the archive_unit_* checks sbin/gyrocal-archive (archive/) and
# hold gyrocal-archive.service to gyrocald.service's bound.
set(_checks
    install_into_a_temporary_prefix install
    every_file_installed layout
    unit_and_config_name_the_install_prefix paths
    unit_passes_verify verify
    unit_exposure_at_most_1_4 exposure
    archive_unit_passes_verify archive-verify
    archive_unit_exposure_at_most_1_4 archive-exposure
    sysusers_tmpfiles_make_the_user_and_directories accounts
    temporary_prefix_removed clean)
set(_names)
while(_checks)
    list(POP_FRONT _checks name check)
    add_test(NAME systemd.${name} COMMAND ${_script} ${check} ${_args})
    if(check STREQUAL "install")
        set_tests_properties(systemd.${name} PROPERTIES FIXTURES_SETUP gyrocal_systemd_prefix)
    elseif(check STREQUAL "clean")
        set_tests_properties(systemd.${name} PROPERTIES FIXTURES_CLEANUP gyrocal_systemd_prefix)
    else()
        set_tests_properties(systemd.${name} PROPERTIES FIXTURES_REQUIRED gyrocal_systemd_prefix)
    endif()
    list(APPEND _names systemd.${name})
endwhile()
set_tests_properties(${_names} PROPERTIES LABELS integration SKIP_RETURN_CODE 77)
gyrocal_test_timeout(120 ${_names})
