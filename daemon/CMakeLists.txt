add_subdirectory(journal)
add_subdirectory(protocol)
add_subdirectory(cli)
