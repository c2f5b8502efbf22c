# The control API's wire protocol, pure (no sockets, no I/O): the version banner, line framing,
# request decoding and reply/event encoding that gyrocald serves and the gyrocal CLI speaks.
add_library(gyrocal_control_protocol
    src/banner.cpp
    src/line_assembler.cpp
    src/reply.cpp
    src/request.cpp
    src/wire.cpp)
add_library(gyrocal::control_protocol ALIAS gyrocal_control_protocol)
target_include_directories(gyrocal_control_protocol PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: the headers hand out JSON values (request ids, reply bodies) and Results.
target_link_libraries(gyrocal_control_protocol
    PUBLIC gyrocal::base nlohmann_json::nlohmann_json PRIVATE gyrocal_warnings)
target_compile_definitions(gyrocal_control_protocol PRIVATE
    GYROCAL_RELEASE="${PROJECT_VERSION}")
