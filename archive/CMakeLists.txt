# gyrocal-archive (issue 26 item 1): follows stations' journals read-only and mirrors them into
# PostgreSQL. A library the tests link (config, migrations, the copier, the verifier) and a thin
# main(). migrations/NNN_*.sql are embedded in the program, in their number's order.
# config.cpp: archive.yaml; migrations.cpp: the schema's versions; copier.cpp: one journal into
# PostgreSQL; follow.cpp: the polling loop and the reconnects; verify.cpp: the chains recomputed
# from PostgreSQL's copy.
file(GLOB _gyrocal_migrations CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/migrations/*.sql)
list(SORT _gyrocal_migrations)
set(GYROCAL_ARCHIVE_MIGRATIONS "")
foreach(_file IN LISTS _gyrocal_migrations)
    get_filename_component(_name ${_file} NAME_WE)
    string(REGEX MATCH "^[0-9]+" _version "${_name}")
    if(NOT _version)
        message(FATAL_ERROR "${_file}: a migration's name begins with its number (001_name.sql)")
    endif()
    math(EXPR _version "${_version}")  # 001 -> 1
    file(READ ${_file} _sql)
    string(APPEND GYROCAL_ARCHIVE_MIGRATIONS
           "    {${_version}, \"${_name}\", R\"gyrocal_sql(${_sql})gyrocal_sql\"},\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
endforeach()
configure_file(src/migrations_list.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/migrations_list.cpp @ONLY)

add_library(gyrocal_archive src/config.cpp src/migrations.cpp src/copier.cpp src/follow.cpp
                            src/verify.cpp ${CMAKE_CURRENT_BINARY_DIR}/migrations_list.cpp)
add_library(gyrocal::archive ALIAS gyrocal_archive)
target_include_directories(gyrocal_archive PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(gyrocal_archive PUBLIC gyrocal::api PkgConfig::PQXX spdlog::spdlog
                                      PRIVATE gyrocal::journal gyrocal::station SQLite::SQLite3
                                              yaml-cpp gyrocal_warnings)

add_executable(gyrocal-archive src/main.cpp)
target_link_libraries(gyrocal-archive PRIVATE gyrocal::archive gyrocal::records_page CLI11::CLI11
                                              gyrocal_warnings)
install(TARGETS gyrocal-archive RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
# CLI11's split(), inlined into main(), trips GCC 12's null-dereference false positive in
# std::string's move (as Asio's does in daemon/gyrocald): code we do not own.
set_source_files_properties(src/main.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
