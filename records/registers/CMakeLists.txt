# The registers: read-only queries of the archive, their tables, JSON and plot.
add_library(gyrocal_records
    src/registers.cpp
    src/render.cpp
    src/plot.cpp)
add_library(gyrocal::records ALIAS gyrocal_records)
target_include_directories(gyrocal_records PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PRIVATE: libpqxx and cairo stay in the sources; the headers hand out plain values.
target_link_libraries(gyrocal_records
    PUBLIC gyrocal::base
    PRIVATE PkgConfig::PQXX PkgConfig::CAIRO nlohmann_json::nlohmann_json gyrocal_warnings)
