# The operator console's HTTP front (docs/console.md "The web console"): routes, the Beast server (plain
# and TLS) and the dashboard page, over a Backend the daemon implements.
set(_dashboard_cpp ${CMAKE_CURRENT_BINARY_DIR}/dashboard_asset.cpp)
# The page as served (one file: its style and script parts inlined), also what the browser
# test's fake console serves.
set(_dashboard_page ${CMAKE_CURRENT_BINARY_DIR}/dashboard.html)
set(_dashboard_parts ${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard.html
    ${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard.css
    ${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard-lang.js
    ${CMAKE_CURRENT_SOURCE_DIR}/assets/dashboard-day.js)
add_custom_command(
    OUTPUT ${_dashboard_page}
    COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/assets -DOUTPUT=${_dashboard_page}
            -P ${PROJECT_SOURCE_DIR}/cmake/AssembleDashboard.cmake
    DEPENDS ${_dashboard_parts} ${PROJECT_SOURCE_DIR}/cmake/AssembleDashboard.cmake
    COMMENT "Assembling the dashboard page")
add_custom_command(
    OUTPUT ${_dashboard_cpp}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${_dashboard_page}
            -DOUTPUT=${_dashboard_cpp} -DNAMESPACE=gyrocal::http -DFUNCTION=dashboard_html
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${_dashboard_page} ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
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
