add_subdirectory(api)
add_subdirectory(metrology)
add_subdirectory(analysis)
add_subdirectory(cli)
