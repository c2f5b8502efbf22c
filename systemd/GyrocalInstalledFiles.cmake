# The files that name the directories of an install: gyrocald.service (ExecStart=, --config)
# and gyrocald.yaml (plugins, stations, procedures). They are generated for the prefix they are
# installed into: once at configure time, into the build tree (for reading, and for
# `systemd-analyze security --offline=yes build/systemd/gyrocald.service`), and again by
# `cmake --install` (systemd/CMakeLists.txt), whose --prefix may differ from the prefix the
# project was configured with. Runs in both contexts, so it uses only script-mode commands.

# A GNUInstallDirs directory the way install(DESTINATION) takes it: relative to the prefix, or
# absolute as given (-DCMAKE_INSTALL_SYSCONFDIR=/etc). The generated files then name exactly
# the places the files are installed to.
function(gyrocal_full_dir out dir)
    if(IS_ABSOLUTE "${dir}")
        set(${out} "${dir}" PARENT_SCOPE)
    else()
        set(${out} "${CMAKE_INSTALL_PREFIX}/${dir}" PARENT_SCOPE)
    endif()
endfunction()

# The sysconfdir by GNUInstallDirs' rule for it, applied at install time: a relative sysconfdir
# hangs off the root, not the prefix, when the prefix is / or /usr (`etc` → /etc), and off the
# prefix otherwise. So one build folder, configured with the default relative `etc`, installs
# into a temporary prefix for its tests and into /usr, /etc for the Debian package
# (cmake/Packaging.cmake), and no second build with other directories is needed.
function(gyrocal_full_sysconfdir out dir)
    if(IS_ABSOLUTE "${dir}")
        set(${out} "${dir}" PARENT_SCOPE)
    elseif(CMAKE_INSTALL_PREFIX MATCHES "^/(usr/?)?$")
        set(${out} "/${dir}" PARENT_SCOPE)
    else()
        set(${out} "${CMAKE_INSTALL_PREFIX}/${dir}" PARENT_SCOPE)
    endif()
endfunction()

# gyrocal_configure_installed_files(OUT_DIR SOURCE_DIR SBINDIR SYSCONFDIR DATADIR PLUGINDIR)
# Writes OUT_DIR/gyrocald.service, OUT_DIR/gyrocal-archive.service and OUT_DIR/gyrocald.yaml
# for CMAKE_INSTALL_PREFIX.
function(gyrocal_configure_installed_files out_dir source_dir sbindir sysconfdir datadir
                                           plugindir)
    gyrocal_full_dir(GYROCAL_FULL_SBINDIR "${sbindir}")
    gyrocal_full_sysconfdir(GYROCAL_FULL_SYSCONFDIR "${sysconfdir}")
    gyrocal_full_dir(GYROCAL_FULL_DATADIR "${datadir}")
    gyrocal_full_dir(GYROCAL_FULL_PLUGINDIR "${plugindir}")
    configure_file("${source_dir}/systemd/gyrocald.service.in" "${out_dir}/gyrocald.service"
                   @ONLY)
    configure_file("${source_dir}/systemd/gyrocal-archive.service.in"
                   "${out_dir}/gyrocal-archive.service" @ONLY)
    configure_file("${source_dir}/config/gyrocald.yaml.in" "${out_dir}/gyrocald.yaml" @ONLY)
endfunction()
