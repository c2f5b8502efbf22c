add_subdirectory(api)
add_subdirectory(serial)
add_subdirectory(sim)
