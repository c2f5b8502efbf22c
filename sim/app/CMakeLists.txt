add_executable(gyrocal-sim main.cpp recording.cpp)
target_link_libraries(gyrocal-sim PRIVATE gyrocal::sim_servers gyrocal::sim_capture
                                          nlohmann_json::nlohmann_json Threads::Threads
                                          CLI11::CLI11 gyrocal_warnings)
target_compile_definitions(gyrocal-sim PRIVATE GYROCAL_RELEASE="${PROJECT_VERSION}")
install(TARGETS gyrocal-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
