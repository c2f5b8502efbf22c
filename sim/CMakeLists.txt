add_subdirectory(physics)
add_subdirectory(config)
add_subdirectory(servers)
add_subdirectory(app)
