#pragma once
// SHA-256 (FIPS 180-4), for the hashes that pin a session to the exact station and procedure
// files it ran with. OpenSSL's libcrypto computes it (EVP_sha256); not for secrets.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace gyrocal {

// An incremental hash: update() any number of times, then digest() or hex() once. Copy and move
// are deleted (it owns a libcrypto context); one thread uses it at a time.
class Sha256 {
  public:
    Sha256();
    ~Sha256();
    Sha256(const Sha256&) = delete;
    Sha256& operator=(const Sha256&) = delete;
    Sha256(Sha256&&) = delete;
    Sha256& operator=(Sha256&&) = delete;

    void update(std::string_view bytes);
    std::array<std::uint8_t, 32> digest();  // finishes; the object is spent afterwards
    std::string hex();                      // digest() as 64 lowercase hex digits

  private:
    struct Context;
    std::unique_ptr<Context> context_;
};

std::string sha256_hex(std::string_view bytes);

}  // namespace gyrocal
