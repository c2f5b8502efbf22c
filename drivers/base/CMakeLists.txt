# The vocabulary every layer shares (issue 29 item 3): units, time, results and input
# diagnostics, files, the YAML reader every config goes through, hashes and the check of text
# from outside. No devices, no plugins, no logging: metrology and procedures link this alone.
add_library(gyrocal_base
    src/base64.cpp
    src/clock.cpp
    src/diagnostic.cpp
    src/file_io.cpp
    src/pointing.cpp
    src/result.cpp
    src/sha256.cpp
    src/text.cpp
    src/yaml_reader.cpp)
add_library(gyrocal::base ALIAS gyrocal_base)
# The headers keep their gyrocal/api/ names: the split changed which library holds a header,
# not how anyone includes it.
target_include_directories(gyrocal_base PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# PUBLIC: yaml_reader.hpp hands out YAML nodes. PRIVATE: libcrypto (SHA-256, base64) stays
# behind sha256.hpp and base64.hpp.
target_link_libraries(gyrocal_base PUBLIC yaml-cpp PRIVATE OpenSSL::Crypto gyrocal_warnings)
set_target_properties(gyrocal_base PROPERTIES POSITION_INDEPENDENT_CODE ON)
