# gyrocald under systemd: the unit, its system user (sysusers.d), its directories (tmpfiles.d),
# the daemon's default configuration and the stations it finds at start. The daemon binary is
# installed by daemon/gyrocald (to CMAKE_INSTALL_SBINDIR, where the unit's ExecStart= looks).
# Directories are GNUInstallDirs' and relative to the prefix unless given absolute; a relative
# sysconfdir is /etc for the prefixes / and /usr, at install time (GyrocalInstalledFiles.cmake).
set(GYROCAL_SYSTEMD_UNITDIR lib/systemd/system CACHE STRING
    "Where gyrocald.service is installed (relative to the prefix, or absolute)")
set(GYROCAL_SYSUSERSDIR lib/sysusers.d CACHE STRING
    "Where the sysusers.d entry for user gyrocal is installed")
set(GYROCAL_TMPFILESDIR lib/tmpfiles.d CACHE STRING
    "Where the tmpfiles.d entry for gyrocald's directories is installed")

include(GyrocalInstalledFiles.cmake)
set(_gyrocal_dirs "${CMAKE_INSTALL_SBINDIR}" "${CMAKE_INSTALL_SYSCONFDIR}"
                  "${CMAKE_INSTALL_DATADIR}" "${GYROCAL_PLUGIN_INSTALL_DIR}")
# The build tree's copy, for the configured prefix.
gyrocal_configure_installed_files(${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                                  ${_gyrocal_dirs})

# The installed copies, for the prefix of this install (`cmake --install --prefix` included),
# written to a folder of their own per destination so that two installs running at once (ctest
# -j) do not overwrite each other's files. file(INSTALL) is what install(FILES) runs: it adds
# DESTDIR and records the files in install_manifest.txt.
install(CODE "
    include(\"${CMAKE_CURRENT_SOURCE_DIR}/GyrocalInstalledFiles.cmake\")
    string(MD5 _gyrocal_key \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}\")
    set(_gyrocal_out \"${CMAKE_CURRENT_BINARY_DIR}/for-install/\${_gyrocal_key}\")
    gyrocal_configure_installed_files(\"\${_gyrocal_out}\" \"${PROJECT_SOURCE_DIR}\"
        \"${CMAKE_INSTALL_SBINDIR}\" \"${CMAKE_INSTALL_SYSCONFDIR}\" \"${CMAKE_INSTALL_DATADIR}\"
        \"${GYROCAL_PLUGIN_INSTALL_DIR}\")
    gyrocal_full_dir(_gyrocal_unitdir \"${GYROCAL_SYSTEMD_UNITDIR}\")
    gyrocal_full_sysconfdir(_gyrocal_confdir \"${CMAKE_INSTALL_SYSCONFDIR}\")
    set(_gyrocal_confdir \"\${_gyrocal_confdir}/gyrocal\")
    file(INSTALL DESTINATION \"\${_gyrocal_unitdir}\" TYPE FILE
         FILES \"\${_gyrocal_out}/gyrocald.service\"
               \"\${_gyrocal_out}/gyrocal-archive.service\")
    file(INSTALL DESTINATION \"\${_gyrocal_confdir}\" TYPE FILE
         FILES \"\${_gyrocal_out}/gyrocald.yaml\")
    file(REMOVE_RECURSE \"\${_gyrocal_out}\")
    # The stations gyrocald offers: the embedded simulated station, with the protocol files
    # beside it, because station files name them as protocols/*.yaml relative to their own
    # folder (and the simulator defaults to protocols/ there). A laboratory adds its own
    # station files here.
    file(INSTALL DESTINATION \"\${_gyrocal_confdir}/stations\" TYPE FILE
         FILES \"${PROJECT_SOURCE_DIR}/config/sim.yaml\")
    file(INSTALL DESTINATION \"\${_gyrocal_confdir}/stations\" TYPE DIRECTORY
         FILES \"${PROJECT_SOURCE_DIR}/config/protocols\")
")

install(FILES sysusers.d/gyrocal.conf DESTINATION ${GYROCAL_SYSUSERSDIR})
install(FILES tmpfiles.d/gyrocal.conf DESTINATION ${GYROCAL_TMPFILESDIR})

