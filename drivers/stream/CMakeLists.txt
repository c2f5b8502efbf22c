# The protocol-file driver (stream-turntable): any ASCII turntable controller a protocol file
# describes, over a serial line (the serial drivers' SerialLink, libserial) or TCP (Boost.Asio).
# A static PIC library that tests and `gyrocal probe` link directly, and the gyrocal-stream
# plugin that wraps it.
add_library(gyrocal_drivers_stream STATIC
    src/config.cpp
    src/protocol_file.cpp
    src/stream_link.cpp
    src/stream_turntable.cpp
    src/template.cpp)
add_library(gyrocal::drivers_stream ALIAS gyrocal_drivers_stream)
target_include_directories(gyrocal_drivers_stream PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_drivers_stream
    PUBLIC gyrocal::api
    PRIVATE gyrocal::drivers_serial Boost::headers spdlog::spdlog gyrocal_warnings)
set_target_properties(gyrocal_drivers_stream PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
# GCC 12 at -O2 reports a null dereference inside Boost.Asio's scheduler: a false positive in
# code we do not own (as daemon/gyrocald/CMakeLists.txt says).
set_source_files_properties(src/stream_link.cpp PROPERTIES COMPILE_OPTIONS "-Wno-null-dereference")

gyrocal_add_plugin(stream SOURCES src/plugin.cpp LIBS gyrocal_drivers_stream)
