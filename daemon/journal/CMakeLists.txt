# The session journal: sessions, events, runs, readings, results and certificates in SQLite.
# journal.cpp: opening and the writes; sqlite.cpp: the SQLite RAII wrapper; schema.cpp: the schema
# and its migrations; chain.cpp: the hash chain and its tombstones; verify.cpp: the chain
# recomputed; queries.cpp: the statements and reads; identity.cpp: the journal's identity and
# the procedure files of each session; station_key.cpp: the station's Ed25519 key; signing.cpp:
# the signed chain heads; static_chunks.cpp: the static records' chunks (issue 27).
add_library(gyrocal_journal src/journal.cpp src/identity.cpp src/sqlite.cpp src/schema.cpp
                            src/signing.cpp src/station_key.cpp
                            src/chain.cpp src/verify.cpp src/queries.cpp
                            src/latency_histogram.cpp src/static_chunks.cpp)
add_library(gyrocal::journal ALIAS gyrocal_journal)
target_include_directories(gyrocal_journal PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gyrocal_journal PUBLIC gyrocal::analysis gyrocal::api
                                      PRIVATE SQLite::SQLite3 OpenSSL::Crypto gyrocal_warnings)
