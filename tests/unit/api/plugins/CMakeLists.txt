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
