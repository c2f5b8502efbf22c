# The web console's bearer tokens (docs/console.md "Tokens"): their file of salted hashes, making,
# revoking and checking one. No sockets and no HTTP: gyrocald's Server owns the store, the
# socket verbs and the HTTP front call it.
add_library(gyrocal_tokens src/token_store.cpp)
add_library(gyrocal::tokens ALIAS gyrocal_tokens)
target_include_directories(gyrocal_tokens PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# PUBLIC: the header hands out Results and throws InputError. PRIVATE: libcrypto (RAND_bytes,
# CRYPTO_memcmp) and the JSON of the file stay in the source. The text check is the base's
# (api/text.hpp), so the store does not link the control protocol.
target_link_libraries(gyrocal_tokens
    PUBLIC gyrocal::base
    PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto
            gyrocal_warnings)
