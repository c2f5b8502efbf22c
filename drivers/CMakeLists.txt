add_subdirectory(api)
add_subdirectory(can)
add_subdirectory(trigger)
