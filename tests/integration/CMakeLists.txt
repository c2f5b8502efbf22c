add_subdirectory(sim)
add_subdirectory(drivers)
add_subdirectory(station)
add_subdirectory(install)
