#pragma once
// The station's key (issue 30 item 2; docs/certificate.md "The records' integrity"): an Ed25519
// key pair, through OpenSSL's libcrypto, whose private half signs every chain head the journal
// commits and whose public half is recorded in the journal beside the signatures, so anyone
// with the journal alone, or with the public key given out of band, can tell a chain that was
// rewritten without the key. The private key is a PKCS#8 PEM file outside the journal, readable
// by gyrocald alone (mode 0600): a file others may read is refused, with the chmod that fixes it.
//
// A StationKey is immutable once loaded; sign() and verify() may be called from any thread.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal::journal {

// The raw Ed25519 public key (RFC 8032, 32 bytes).
using PublicKey = std::array<std::uint8_t, 32>;

// SHA-256 of the raw public key, 64 lower-case hex digits (what the journal records).
std::string key_fingerprint(const PublicKey& key);
// "SHA256:1a2b3c4d 5e6f…": the fingerprint in eight groups of eight digits, for people
// (`gyrocal key show`, the certificate, the DCC).
std::string grouped_fingerprint(std::string_view hex_fingerprint);

// Whether `signature` is `key`'s Ed25519 signature of `message`.
bool verify_signature(const PublicKey& key, std::string_view message, std::string_view signature);

// A public key in a PEM file (`SubjectPublicKeyInfo`, what `gyrocal key create` writes beside
// the private key as `<key>.pub`), or a private key's PEM, whose public half is taken.
Result<PublicKey> load_public_key(const std::filesystem::path& file);

class StationKey {
  public:
    // Reads the private key. Refuses a file that is missing, not a regular file, readable or
    // writable by group or others ("run: chmod 600 FILE"), or not an Ed25519 PEM key.
    static Result<StationKey> load(const std::filesystem::path& file);
    // Draws a new key pair and writes it: the private key to `file` (O_CREAT | O_EXCL |
    // O_NOFOLLOW, mode 0600; an existing file is never overwritten) and the public key to
    // `file` + ".pub" (0644). Errc::invalid_state when either exists.
    static Result<StationKey> create(const std::filesystem::path& file);

    StationKey(StationKey&&) noexcept;
    StationKey& operator=(StationKey&&) noexcept;
    StationKey(const StationKey&) = delete;
    StationKey& operator=(const StationKey&) = delete;
    ~StationKey();

    const PublicKey& public_key() const { return public_; }
    const std::string& fingerprint() const { return fingerprint_; }  // key_fingerprint()
    // The 64-byte Ed25519 signature of `message`.
    std::string sign(std::string_view message) const;

  private:
    struct Impl;
    explicit StationKey(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
    PublicKey public_{};
    std::string fingerprint_;
};

// The key every Journal of this process signs its chain heads with (gyrocald installs it at
// start, before any session opens its connection); none: heads are committed unsigned. Any
// thread; a Journal reads it at each commit.
void set_station_key(std::shared_ptr<const StationKey> key);
std::shared_ptr<const StationKey> station_key();

// What a chain head's signature covers: the session, the head's seq and its hash, after a
// domain tag so the signature means nothing else.
std::string head_message(std::string_view session_id, std::int64_t seq, std::string_view hash);

}  // namespace gyrocal::journal
