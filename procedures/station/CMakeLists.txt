# The station model: a station file read once, parsed once and checked whole into one value
# that the compiler, the analysis, the device factory, the outputs, the CLI and the daemon take.
add_library(gyrocal_station src/laboratory.cpp src/station.cpp)
add_library(gyrocal::station ALIAS gyrocal_station)
target_include_directories(gyrocal_station PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PUBLIC: station.hpp holds the engine's limits, the analysis inputs and the api's document.
# Not the report: the laboratory's identity and signatories are the station's
# (laboratory_identity.hpp), and the report takes them from here.
target_link_libraries(gyrocal_station
    PUBLIC gyrocal::engine gyrocal::analysis gyrocal::api
    PRIVATE gyrocal_warnings)
