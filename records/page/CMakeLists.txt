# The records page (docs/records.md "The page"): the registers over HTTP on loopback, behind
# the console's tokens, served by gyrocal-archive serve. The page is one embedded file.
set(_records_cpp ${CMAKE_CURRENT_BINARY_DIR}/records_asset.cpp)
add_custom_command(
    OUTPUT ${_records_cpp}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/assets/records.html
            -DOUTPUT=${_records_cpp} -DNAMESPACE=gyrocal::records -DFUNCTION=records_html
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/records.html ${PROJECT_SOURCE_DIR}/cmake/EmbedFile.cmake
    COMMENT "Embedding the records page")
add_library(gyrocal_records_page src/page_server.cpp src/archive_commands.cpp ${_records_cpp})
add_library(gyrocal::records_page ALIAS gyrocal_records_page)
target_include_directories(gyrocal_records_page PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: archive_commands.hpp declares its commands on the program's CLI11 app.
target_link_libraries(gyrocal_records_page
    PUBLIC CLI11::CLI11
    PRIVATE gyrocal::records gyrocal::tokens Boost::headers nlohmann_json::nlohmann_json
            gyrocal_warnings)
# Asio's scheduler trips GCC 12's null-dereference false positive (as in daemon/http).
set_source_files_properties(src/page_server.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
