# The simulator's protocol servers: each device behind the wire protocol a driver speaks to the
# real one (Modbus TCP/RTU via libmodbus's server API, ASCII and framed serial on ptys, CAN
# frames on a socket carrier), with link-fault injection. They start from a SimConfig
# (sim/config).
add_library(gyrocal_sim_servers
    src/can_gyro_server.cpp
    src/line_turntable_server.cpp
    src/modbus_server.cpp
    src/pty.cpp
    src/pty_server.cpp
    src/serial_gyro_server.cpp
    src/sim_servers.cpp
    src/server_thread.cpp)
add_library(gyrocal::sim_servers ALIAS gyrocal_sim_servers)
target_include_directories(gyrocal_sim_servers PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_sim_servers
    PUBLIC gyrocal::sim_config gyrocal::sim_physics
    PRIVATE PkgConfig::MODBUS Threads::Threads gyrocal_warnings)
set_target_properties(gyrocal_sim_servers PROPERTIES POSITION_INDEPENDENT_CODE ON)
