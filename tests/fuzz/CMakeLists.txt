# Fuzz targets: <name>.cpp defines LLVMFuzzerTestOneInput and corpus/<name>/ holds its seed
# inputs; <name>.dict and <name>.options, where there are any, are the dictionary and the
# libFuzzer flags scripts/fuzz gives it (docs/fuzzing.md "Fuzzing").
#
# In a fuzz build (GYROCAL_FUZZ, clang) each becomes fuzz/fuzz_<name>, linked with libFuzzer,
# for scripts/fuzz. In every other build each is linked with replay_main.cpp instead and runs
# its corpus once as the unit test fuzz_replay.<name>, so the corpora, and every crash input
# added to them, keep passing between fuzz runs.
set(GYROCAL_FUZZ_CORPUS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(GYROCAL_FUZZ)
    add_custom_target(gyrocal_fuzzers)
endif()

# LIBS: the libraries the target links. SOURCES and INCLUDES: a parser's own source file compiled
# into the target instead, with the include folders it needs, where its library is built around
# something the parser does not use (PostgreSQL, the daemon's Asio server): the fuzz build then
# instruments the parser without building that library with the sanitizers.
function(gyrocal_add_fuzz_target name)
    cmake_parse_arguments(ARG "" "" "LIBS;SOURCES;INCLUDES" ${ARGN})
    if(GYROCAL_FUZZ)
        set(target fuzz_${name})
        add_executable(${target} ${name}.cpp ${ARG_SOURCES})
        target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
        target_link_options(${target} PRIVATE -fsanitize=fuzzer)
        set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
        add_dependencies(gyrocal_fuzzers ${target})
    else()
        set(target fuzz_replay_${name})
        add_executable(${target} ${name}.cpp replay_main.cpp ${ARG_SOURCES})
        add_test(NAME fuzz_replay.${name} COMMAND ${target} ${GYROCAL_FUZZ_CORPUS_DIR}/${name})
        set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS unit TIMEOUT 60)
    endif()
    target_include_directories(${target} PRIVATE ${ARG_INCLUDES})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} gyrocal_warnings)
    target_compile_definitions(${target} PRIVATE GYROCAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

# The control API (daemon/protocol).
gyrocal_add_fuzz_target(line_assembler LIBS gyrocal::control_protocol)
gyrocal_add_fuzz_target(request LIBS gyrocal::control_protocol)
# The version banner, the first line a client reads from gyrocald.
gyrocal_add_fuzz_target(banner LIBS gyrocal::control_protocol)
# The web console's tokens file (daemon/tokens).
gyrocal_add_fuzz_target(tokens_file LIBS gyrocal::tokens)
gyrocal_add_fuzz_target(http_request LIBS gyrocal::http gyrocal::control_protocol)
# Readings and station files (procedures/analysis, procedures/engine).
gyrocal_add_fuzz_target(raw_csv LIBS gyrocal::analysis)
# The static record of the Allan deviation (procedures/metrology, issue 27).
gyrocal_add_fuzz_target(static_csv LIBS gyrocal::metrology)
gyrocal_add_fuzz_target(procedure LIBS gyrocal::engine)
gyrocal_add_fuzz_target(station LIBS gyrocal::station)
gyrocal_add_fuzz_target(laboratory LIBS gyrocal::station)
# The wire-protocol codecs (drivers/api/src/protocol).
gyrocal_add_fuzz_target(can_frame LIBS gyrocal::api)
gyrocal_add_fuzz_target(gyro_can_layout LIBS gyrocal::api)
gyrocal_add_fuzz_target(serial_gyro LIBS gyrocal::api)
gyrocal_add_fuzz_target(line_protocol LIBS gyrocal::api)
gyrocal_add_fuzz_target(register_map LIBS gyrocal::api)
# The simulator's captures (sim/capture), which `gyrocal-sim --replay` reads from outside.
gyrocal_add_fuzz_target(capture LIBS gyrocal::sim_capture)
# A station file's sim: section (sim/config), which gyrocal-sim and the sim plugin read.
gyrocal_add_fuzz_target(sim_config LIBS gyrocal::sim_config)
# The protocol-file driver's file parser and format engine (drivers/stream, issue 28).
gyrocal_add_fuzz_target(protocol_file LIBS gyrocal::drivers_stream)
# The configuration files of the daemon and of gyrocal-archive (daemon/gyrocald, daemon/alerts,
# archive/): each parser's file on its own (SOURCES above).
gyrocal_add_fuzz_target(daemon_config
    SOURCES ${PROJECT_SOURCE_DIR}/daemon/gyrocald/src/config.cpp
    INCLUDES ${PROJECT_SOURCE_DIR}/daemon/gyrocald/include ${PROJECT_SOURCE_DIR}/daemon/session/include
    LIBS gyrocal::station gyrocal::http gyrocal::alerts yaml-cpp)
gyrocal_add_fuzz_target(alerts_config LIBS gyrocal::alerts gyrocal::base yaml-cpp)
gyrocal_add_fuzz_target(archive_config
    SOURCES ${PROJECT_SOURCE_DIR}/archive/src/config.cpp
    INCLUDES ${PROJECT_SOURCE_DIR}/archive/include
    LIBS gyrocal::base yaml-cpp)
