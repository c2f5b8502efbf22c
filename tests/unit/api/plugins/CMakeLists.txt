# fake_plugin(<case> <definitions...>): tests/plugins/<case>/gyrocal-fake.so
function(fake_plugin case)
    set(target test_plugin_${case})
    add_library(${target} MODULE fake_plugin.cpp)
    set_target_properties(${target} PROPERTIES
        PREFIX "" OUTPUT_NAME gyrocal-fake
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/test-plugins/${case}
        CXX_VISIBILITY_PRESET hidden)
    target_compile_definitions(${target} PRIVATE ${ARGN})
    target_link_libraries(${target} PRIVATE gyrocal::api)
endfunction()

fake_plugin(good)
fake_plugin(wrong_abi FAKE_ABI=99)
fake_plugin(no_entry FAKE_NO_ENTRY)
fake_plugin(duplicate FAKE_TYPE="fake-turntable")

# other_headers: the same source compiled against a copy of the interface headers in which
# DeviceStats has one member more, with the copy's own stamp (cmake/GyrocalAbiStamp.cmake over
# the copy): what a plugin built against another gyrocal's headers looks like to the registry.
set(other ${CMAKE_CURRENT_BINARY_DIR}/other_headers/include)
file(COPY ${PROJECT_SOURCE_DIR}/drivers/api/include/ ${PROJECT_SOURCE_DIR}/drivers/base/include/
     DESTINATION ${other} FILES_MATCHING PATTERN "*.hpp" PATTERN "device.hpp" EXCLUDE)
file(READ ${PROJECT_SOURCE_DIR}/drivers/api/include/gyrocal/api/device.hpp device_hpp)
set(anchor "    std::uint64_t requests = 0;\n")
string(FIND "${device_hpp}" "${anchor}" at)
if(at EQUAL -1)
    message(FATAL_ERROR "tests/unit/api/plugins: device.hpp no longer has the line to change")
endif()
string(REPLACE "${anchor}" "${anchor}    std::uint64_t other_headers = 0;\n" device_hpp
       "${device_hpp}")
set(written "")
if(EXISTS ${other}/gyrocal/api/device.hpp)
    file(READ ${other}/gyrocal/api/device.hpp written)
endif()
if(NOT "${written}" STREQUAL "${device_hpp}")  # rewritten only when it changes: no needless rebuilds
    file(WRITE ${other}/gyrocal/api/device.hpp "${device_hpp}")
endif()
file(GLOB other_roots RELATIVE ${PROJECT_SOURCE_DIR}/drivers/api/include
     ${PROJECT_SOURCE_DIR}/drivers/api/include/gyrocal/api/*.hpp)
gyrocal_abi_stamp(other_stamp ROOTS ${other_roots} INCLUDE_DIRS ${other})
gyrocal_write_abi_stamp(${other_stamp} ${other})
set(GYROCAL_OTHER_ABI_STAMP ${other_stamp} PARENT_SCOPE)
fake_plugin(other_headers)
target_include_directories(test_plugin_other_headers BEFORE PRIVATE ${other})
