add_subdirectory(metrology)
add_subdirectory(results)
add_subdirectory(analysis)
add_subdirectory(report)
add_subdirectory(engine)
add_subdirectory(station)

# The clause 7 procedures, for `gyrocal validate|run --procedure`.
install(DIRECTORY clause7/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrocal/procedures
        FILES_MATCHING PATTERN "*.yaml")
# Supplementary procedures, outside the specification (allan.yaml, issue 27).
install(DIRECTORY supplementary/ DESTINATION ${CMAKE_INSTALL_DATADIR}/gyrocal/procedures/supplementary
        FILES_MATCHING PATTERN "*.yaml")
add_subdirectory(runner)
add_subdirectory(outputs)
