# The operator console's HTTP front (docs/console.md "The web console"): routes, the Beast server (plain
# and TLS) and the dashboard page, over a Backend the daemon implements.
set(_dashboard_cpp ${CMAKE_CURRENT_BINARY_DIR}/dashboard_asset.cpp)
add_custom_command(
    OUTPUT ${_dashboard_cpp}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard.html
            -DOUTPUT=${_dashboard_cpp} -DNAMESPACE=gyrocal::http -DFUNCTION=dashboard_html
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard.html
            ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    COMMENT "Embedding the dashboard page")

add_library(gyrocal_http
    src/config.cpp
    src/routes.cpp
    src/http_server.cpp
    src/listener.cpp
    ${_dashboard_cpp})
add_library(gyrocal::http ALIAS gyrocal_http)
target_include_directories(gyrocal_http PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_http
    PUBLIC gyrocal::base gyrocal::tokens Boost::headers
    PRIVATE nlohmann_json::nlohmann_json OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog
            gyrocal_warnings)
# Asio's scheduler, inlined here, trips GCC 12's null-dereference false positive (as in
# daemon/gyrocald).
set_source_files_properties(src/http_server.cpp src/listener.cpp PROPERTIES
                            COMPILE_OPTIONS -Wno-null-dereference)
