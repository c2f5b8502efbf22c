#pragma once
// SHA-256 (FIPS 180-4), for the hashes that pin a session to the exact station and procedure
// files it ran with. Small and dependency-free; not for secrets.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace gyrocal {

class Sha256 {
  public:
    Sha256();
    void update(std::string_view bytes);
    std::array<std::uint8_t, 32> digest();  // finishes; the object is spent afterwards
    std::string hex();                      // digest() as 64 lowercase hex digits

  private:
    void block(const std::uint8_t* p);
    std::array<std::uint32_t, 8> h_;
    std::array<std::uint8_t, 64> buffer_{};
    std::size_t used_ = 0;
    std::uint64_t length_ = 0;  // bytes
};

std::string sha256_hex(std::string_view bytes);

}  // namespace gyrocal
