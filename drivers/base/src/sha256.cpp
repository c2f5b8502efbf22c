#include "gyrocal/api/sha256.hpp"

#include <openssl/evp.h>

#include <stdexcept>

#include "gyrocal/api/hex.hpp"

namespace gyrocal {

namespace {

// libcrypto fails only on allocation or a broken provider set-up: nothing a caller can handle.
void check(int ok, const char* what) {
    if (ok != 1) {
        throw std::runtime_error(std::string{"SHA-256: "} + what + " failed in libcrypto");
    }
}

}  // namespace

struct Sha256::Context {
    struct Free {
        void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
    };
    std::unique_ptr<EVP_MD_CTX, Free> ctx{EVP_MD_CTX_new()};
};

Sha256::Sha256() : context_(std::make_unique<Context>()) {
    check(context_->ctx != nullptr ? 1 : 0, "EVP_MD_CTX_new");
    check(EVP_DigestInit_ex(context_->ctx.get(), EVP_sha256(), nullptr), "EVP_DigestInit_ex");
}

Sha256::~Sha256() = default;

void Sha256::update(std::string_view bytes) {
    check(EVP_DigestUpdate(context_->ctx.get(), bytes.data(), bytes.size()), "EVP_DigestUpdate");
}

std::array<std::uint8_t, 32> Sha256::digest() {
    std::array<std::uint8_t, 32> out{};
    unsigned int size = 0;
    check(EVP_DigestFinal_ex(context_->ctx.get(), out.data(), &size), "EVP_DigestFinal_ex");
    check(size == out.size() ? 1 : 0, "the digest's length");
    return out;
}

std::string Sha256::hex() {
    return to_hex(digest());
}

std::string sha256_hex(std::string_view bytes) {
    std::array<std::uint8_t, 32> out{};
    unsigned int size = 0;
    check(EVP_Digest(bytes.data(), bytes.size(), out.data(), &size, EVP_sha256(), nullptr),
          "EVP_Digest");
    check(size == out.size() ? 1 : 0, "the digest's length");
    return to_hex(out);
}

}  // namespace gyrocal
