add_subdirectory(metrology)
add_subdirectory(analysis)
add_subdirectory(report)
