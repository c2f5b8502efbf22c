add_subdirectory(journal)
add_subdirectory(cli)
