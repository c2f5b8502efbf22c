# The web console's bearer tokens (docs/console.md "Tokens"): their file of salted hashes, making,
# revoking and checking one. No sockets and no HTTP: gyrocald's Server owns the store, the
# socket verbs and the HTTP front call it.
add_library(gyrocal_tokens src/token_store.cpp)
add_library(gyrocal::tokens ALIAS gyrocal_tokens)
target_include_directories(gyrocal_tokens PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: the header hands out Results and throws InputError. PRIVATE: libcrypto (RAND_bytes,
# CRYPTO_memcmp), the JSON of the file and the control API's text check stay in the source.
target_link_libraries(gyrocal_tokens
    PUBLIC gyrocal::api
    PRIVATE gyrocal::control_protocol nlohmann_json::nlohmann_json OpenSSL::Crypto
            gyrocal_warnings)
