add_subdirectory(physics)
add_subdirectory(servers)
add_subdirectory(app)
