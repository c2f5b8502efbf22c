add_executable(gyrocal-sim main.cpp)
target_link_libraries(gyrocal-sim PRIVATE gyrocal::sim_servers nlohmann_json::nlohmann_json
                                          Threads::Threads gyrocal_warnings)
install(TARGETS gyrocal-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
