// The station's Ed25519 key through OpenSSL's libcrypto (issue 30 item 2): loading it with its
// mode checked, making a new pair without ever overwriting one, signing and verifying.

#include "gyrocal/journal/station_key.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <utility>

#include "gyrocal/api/sha256.hpp"

namespace gyrocal::journal {

namespace {

struct PkeyFree {
    void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
using Pkey = std::unique_ptr<EVP_PKEY, PkeyFree>;
struct MdCtxFree {
    void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};
struct BioFree {
    void operator()(BIO* b) const { BIO_free(b); }
};
using Bio = std::unique_ptr<BIO, BioFree>;

std::string read_file(const std::filesystem::path& file, std::string& why) {
    std::FILE* f = std::fopen(file.c_str(), "rb");
    if (f == nullptr) {
        why = std::strerror(errno);
        return {};
    }
    std::string text;
    char buffer[4096];
    std::size_t n = 0;
    while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0 && text.size() < (1U << 16U)) {
        text.append(buffer, n);
    }
    std::fclose(f);
    return text;
}

Result<PublicKey> raw_public(EVP_PKEY* k, const std::filesystem::path& file) {
    if (EVP_PKEY_get_base_id(k) != EVP_PKEY_ED25519) {
        return make_error(Errc::invalid_argument, file.string() + ": not an Ed25519 key");
    }
    PublicKey out{};
    std::size_t size = out.size();
    if (EVP_PKEY_get_raw_public_key(k, out.data(), &size) != 1 || size != out.size()) {
        return make_error(Errc::invalid_argument,
                          file.string() + ": cannot read the Ed25519 public key");
    }
    return out;
}

// Writes `text` to a new file (never an existing one, never through a symlink).
Result<void> write_new(const std::filesystem::path& file, std::string_view text, mode_t mode) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, mode);
    if (fd < 0) {
        return make_error(errno == EEXIST ? Errc::invalid_state : Errc::io,
                          file.string() + ": " +
                              (errno == EEXIST ? std::string{"exists; a key is never overwritten "
                                                             "(move it away first)"}
                                               : std::string{std::strerror(errno)}));
    }
    // The umask may have taken bits the mode asked for; the mode is what the file must have.
    bool ok = ::fchmod(fd, mode) == 0;
    for (std::size_t done = 0; ok && done < text.size();) {
        const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        ok = n > 0;
        done += ok ? static_cast<std::size_t>(n) : 0;
    }
    ok = ok && ::fsync(fd) == 0;
    const int saved = errno;
    ::close(fd);
    if (!ok) {
        ::unlink(file.c_str());
        return make_error(Errc::io, file.string() + ": " + std::strerror(saved));
    }
    return {};
}

std::string pem_of(EVP_PKEY* k, bool private_half) {
    const Bio bio(BIO_new(BIO_s_mem()));
    if (!bio || (private_half
                     ? PEM_write_bio_PrivateKey(bio.get(), k, nullptr, nullptr, 0, nullptr, nullptr)
                     : PEM_write_bio_PUBKEY(bio.get(), k)) != 1) {
        return {};
    }
    char* data = nullptr;
    const long size = BIO_get_mem_data(bio.get(), &data);
    return size > 0 ? std::string(data, static_cast<std::size_t>(size)) : std::string{};
}

std::mutex& key_mutex() {
    static std::mutex m;
    return m;
}
std::shared_ptr<const StationKey>& installed_key() {
    static std::shared_ptr<const StationKey> key;
    return key;
}

}  // namespace

struct StationKey::Impl {
    Pkey key;
};

StationKey::StationKey(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
StationKey::StationKey(StationKey&&) noexcept = default;
StationKey& StationKey::operator=(StationKey&&) noexcept = default;
StationKey::~StationKey() = default;

std::string key_fingerprint(const PublicKey& key) {
    return sha256_hex(std::string_view{reinterpret_cast<const char*>(key.data()), key.size()});
}

std::string grouped_fingerprint(std::string_view hex) {
    std::string out = "SHA256:";
    for (std::size_t i = 0; i < hex.size(); i += 8) {
        if (i > 0) {
            out += ' ';
        }
        out += hex.substr(i, 8);
    }
    return out;
}

std::string head_message(std::string_view session_id, std::int64_t seq, std::string_view hash) {
    // NUL-separated: a session id cannot hold NUL, so no two heads give the same message.
    std::string m = "gyrocal chain head v1";
    m += '\0';
    m += session_id;
    m += '\0';
    m += std::to_string(seq);
    m += '\0';
    m += hash;
    return m;
}

bool verify_signature(const PublicKey& key, std::string_view message, std::string_view signature) {
    const Pkey k(EVP_PKEY_new_raw_public_key(EVP_PKEY_ED25519, nullptr, key.data(), key.size()));
    const std::unique_ptr<EVP_MD_CTX, MdCtxFree> ctx(EVP_MD_CTX_new());
    if (!k || !ctx || EVP_DigestVerifyInit(ctx.get(), nullptr, nullptr, nullptr, k.get()) != 1) {
        return false;
    }
    return EVP_DigestVerify(ctx.get(), reinterpret_cast<const unsigned char*>(signature.data()),
                            signature.size(),
                            reinterpret_cast<const unsigned char*>(message.data()),
                            message.size()) == 1;
}

Result<PublicKey> load_public_key(const std::filesystem::path& file) {
    std::string why;
    const std::string text = read_file(file, why);
    if (!why.empty()) {
        return make_error(Errc::io, file.string() + ": " + why);
    }
    Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
    Pkey k(PEM_read_bio_PUBKEY(bio.get(), nullptr, nullptr, nullptr));
    if (!k) {
        bio.reset(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
        k.reset(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    }
    if (!k) {
        return make_error(Errc::invalid_argument, file.string() + ": not a PEM public key");
    }
    return raw_public(k.get(), file);
}

Result<StationKey> StationKey::load(const std::filesystem::path& file) {
    struct stat st {};
    if (::lstat(file.c_str(), &st) != 0) {
        return make_error(Errc::io, file.string() + ": " + std::strerror(errno) +
                                        " (make the station key with: gyrocal key create --out " +
                                        file.string() + ")");
    }
    if (!S_ISREG(st.st_mode)) {
        return make_error(Errc::invalid_argument, file.string() + ": not a regular file");
    }
    // The key is the only thing that makes an alteration of the journal evident: a copy others
    // could read is no longer the station's alone (issue 30 item 2, as the tokens file, item 7).
    if ((st.st_mode & 077U) != 0) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", st.st_mode & 07777U);
        return make_error(Errc::invalid_argument,
                          file.string() +
                              ": the station key is readable or writable by others "
                              "(mode " +
                              mode + "); run: chmod 600 " + file.string());
    }
    std::string why;
    const std::string text = read_file(file, why);
    if (!why.empty()) {
        return make_error(Errc::io, file.string() + ": " + why);
    }
    const Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
    Pkey k(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
    if (!k) {
        return make_error(Errc::invalid_argument, file.string() + ": not a PEM private key");
    }
    auto pub = raw_public(k.get(), file);
    if (!pub) {
        return pub.error();
    }
    auto impl = std::make_unique<Impl>();
    impl->key = std::move(k);
    StationKey key(std::move(impl));
    key.public_ = pub.value();
    key.fingerprint_ = key_fingerprint(key.public_);
    return key;
}

Result<StationKey> StationKey::create(const std::filesystem::path& file) {
    EVP_PKEY* raw = nullptr;
    EVP_PKEY_CTX* pctx = EVP_PKEY_CTX_new_id(EVP_PKEY_ED25519, nullptr);
    const bool drawn =
        pctx != nullptr && EVP_PKEY_keygen_init(pctx) == 1 && EVP_PKEY_keygen(pctx, &raw) == 1;
    EVP_PKEY_CTX_free(pctx);
    Pkey k(raw);
    if (!drawn || !k) {
        return make_error(Errc::fault, "cannot draw an Ed25519 key");
    }
    const std::filesystem::path pub_file = file.string() + ".pub";
    if (std::error_code ec;
        std::filesystem::exists(std::filesystem::symlink_status(pub_file, ec))) {
        return make_error(Errc::invalid_state, pub_file.string() +
                                                   ": exists; a key is never overwritten (move "
                                                   "it away first)");
    }
    if (auto r = write_new(file, pem_of(k.get(), true), 0600); !r) {
        return r.error();
    }
    if (auto r = write_new(pub_file, pem_of(k.get(), false), 0644); !r) {
        return r.error();
    }
    auto pub = raw_public(k.get(), file);
    if (!pub) {
        return pub.error();
    }
    auto impl = std::make_unique<Impl>();
    impl->key = std::move(k);
    StationKey key(std::move(impl));
    key.public_ = pub.value();
    key.fingerprint_ = key_fingerprint(key.public_);
    return key;
}

std::string StationKey::sign(std::string_view message) const {
    const std::unique_ptr<EVP_MD_CTX, MdCtxFree> ctx(EVP_MD_CTX_new());
    std::string signature(64, '\0');
    std::size_t size = signature.size();
    // Ed25519 takes the message whole (no digest): EVP_DigestSign, not Update/Final.
    if (!ctx || EVP_DigestSignInit(ctx.get(), nullptr, nullptr, nullptr, impl_->key.get()) != 1 ||
        EVP_DigestSign(ctx.get(), reinterpret_cast<unsigned char*>(signature.data()), &size,
                       reinterpret_cast<const unsigned char*>(message.data()),
                       message.size()) != 1) {
        return {};
    }
    signature.resize(size);
    return signature;
}

void set_station_key(std::shared_ptr<const StationKey> key) {
    const std::lock_guard lock(key_mutex());
    installed_key() = std::move(key);
}

std::shared_ptr<const StationKey> station_key() {
    const std::lock_guard lock(key_mutex());
    return installed_key();
}

}  // namespace gyrocal::journal
