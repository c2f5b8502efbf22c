// `gyrocal key create`, `gyrocal key show` and `gyrocal verify --journal --public-key` (issue 30
// item 2), through the command line's own run(): a key made once and never overwritten, its
// fingerprint the SHA-256 of the raw public key (worked out here from the PEM's DER with
// libcrypto, independently of the program), and verify saying which key it trusted.

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/api/sha256.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/journal/station_key.hpp"
#include "temp_file.hpp"

namespace gyrocal::cli {
namespace {

struct Outcome {
    int code = 0;
    std::string out;
    std::string err;
};

Outcome gyrocal(const std::vector<std::string>& args) {
    std::ostringstream out;
    std::ostringstream err;
    Outcome o;
    o.code = run(args, out, err);
    o.out = out.str();
    o.err = err.str();
    return o;
}

// The fingerprint from the .pub file: the DER of an Ed25519 SubjectPublicKeyInfo ends with the
// 32 raw bytes (RFC 8410), hashed here with SHA-256 and grouped by eight digits.
std::string fingerprint_of_pem(const std::filesystem::path& pub) {
    std::FILE* f = std::fopen(pub.c_str(), "r");
    EVP_PKEY* k = PEM_read_PUBKEY(f, nullptr, nullptr, nullptr);
    std::fclose(f);
    unsigned char* der = nullptr;
    const int n = i2d_PUBKEY(k, &der);
    std::string raw(reinterpret_cast<const char*>(der) + n - 32, 32);
    OPENSSL_free(der);
    EVP_PKEY_free(k);
    const std::string hex = sha256_hex(raw);
    std::string grouped = "SHA256:";
    for (std::size_t i = 0; i < 64; i += 8) {
        grouped += (i == 0 ? "" : " ") + hex.substr(i, 8);
    }
    return grouped;
}

void sql(const std::filesystem::path& path, const std::string& text) {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, text.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
        << sqlite3_errmsg(db);
    sqlite3_close(db);
}

TEST(KeyCommand, CreatesAKeyOnceAndShowsTheFingerprintOfItsRawPublicKey) {
    test::TempDir dir;
    const std::string key = (dir.path() / "station-key.pem").string();
    const auto made = gyrocal({"key", "create", "--out", key});
    ASSERT_EQ(made.code, kExitOk) << made.err;
    struct stat st {};
    ASSERT_EQ(::stat(key.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777U, 0600U);
    const std::string expected = fingerprint_of_pem(key + ".pub");
    EXPECT_NE(made.out.find(expected), std::string::npos) << made.out;
    const auto shown = gyrocal({"key", "show", key});
    EXPECT_EQ(shown.code, kExitOk) << shown.err;
    EXPECT_EQ(shown.out, expected + "\n");
    // Never overwritten: the second create fails and the key is the same.
    const auto again = gyrocal({"key", "create", "--out", key});
    EXPECT_EQ(again.code, kExitFailure);
    EXPECT_NE(again.err.find("never overwritten"), std::string::npos) << again.err;
    EXPECT_EQ(gyrocal({"key", "show", key}).out, expected + "\n");
}

TEST(KeyCommand, VerifyNamesTheKeyItTrustedAndAForgedOneWhenTheRealKeyIsGiven) {
    test::TempDir dir;
    const auto key_file = dir.path() / "station-key.pem";
    auto key = journal::StationKey::create(key_file);
    ASSERT_TRUE(key.ok());
    journal::set_station_key(std::make_shared<const journal::StationKey>(std::move(key).value()));
    const auto db = dir.path() / "journal.sqlite";
    {
        auto j = journal::Journal::open(db);
        ASSERT_TRUE(j.ok()) << j.error().describe();
        journal::SessionRecord r;
        r.id = "s1";
        r.station_file = "sim.yaml";
        r.station_sha256 = std::string(64, 'a');
        r.procedure_file = "full.yaml";
        r.procedure_sha256 = std::string(64, 'b');
        ASSERT_TRUE(j.value().create_session(r).ok());
        ASSERT_TRUE(j.value().append_event("s1", journal::EventKind::start, "", 0.0).ok());
    }
    journal::set_station_key(nullptr);
    const std::string fp = fingerprint_of_pem(key_file.string() + ".pub");
    const auto alone = gyrocal({"verify", "s1", "--journal", db.string()});
    EXPECT_EQ(alone.code, kExitOk) << alone.err;
    EXPECT_EQ(alone.out, "journal chain of session s1: 1 rows, intact; signed (2 heads) by " + fp +
                             ", as recorded in the journal\n");
    const auto given = gyrocal(
        {"verify", "s1", "--journal", db.string(), "--public-key", key_file.string() + ".pub"});
    EXPECT_EQ(given.code, kExitOk) << given.err;
    EXPECT_NE(given.out.find(fp + ", the key given"), std::string::npos) << given.out;

    // A forged key recorded in the journal in the station key's place, heads re-signed with it.
    auto forged = journal::StationKey::create(dir.path() / "forged.pem");
    ASSERT_TRUE(forged.ok());
    const auto& f = forged.value();
    std::string pub_hex;
    for (const auto b : f.public_key()) {
        char h[3];
        std::snprintf(h, sizeof h, "%02x", b);
        pub_hex += h;
    }
    std::string resign = "DELETE FROM station_keys; INSERT INTO station_keys VALUES ('" +
                         f.fingerprint() + "', x'" + pub_hex + "', 't');";
    for (const int seq : {0, 1}) {
        sqlite3* d = nullptr;
        ASSERT_EQ(sqlite3_open(db.c_str(), &d), SQLITE_OK);
        sqlite3_stmt* s = nullptr;
        const std::string q =
            "SELECT head_hash FROM chain_heads WHERE head_seq = " + std::to_string(seq);
        ASSERT_EQ(sqlite3_prepare_v2(d, q.c_str(), -1, &s, nullptr), SQLITE_OK);
        ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
        const std::string hash = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
        sqlite3_finalize(s);
        sqlite3_close(d);
        std::string sig_hex;
        for (const char c : f.sign(journal::head_message("s1", seq, hash))) {
            char h[3];
            std::snprintf(h, sizeof h, "%02x", static_cast<unsigned char>(c));
            sig_hex += h;
        }
        resign += "UPDATE chain_heads SET key_fingerprint = '" + f.fingerprint() +
                  "', signature = x'" + sig_hex + "' WHERE head_seq = " + std::to_string(seq) + ";";
    }
    sql(db, resign);
    const auto forged_alone = gyrocal({"verify", "s1", "--journal", db.string()});
    EXPECT_EQ(forged_alone.code, kExitOk);
    EXPECT_NE(forged_alone.out.find(journal::grouped_fingerprint(f.fingerprint())),
              std::string::npos)
        << forged_alone.out;
    const auto caught = gyrocal(
        {"verify", "s1", "--journal", db.string(), "--public-key", key_file.string() + ".pub"});
    EXPECT_EQ(caught.code, kExitFailure);
    EXPECT_EQ(caught.out, "chain_heads row 's1' (chain head 0): signature fails: signed with key " +
                              journal::grouped_fingerprint(f.fingerprint()) +
                              " as the journal records it, not with the key given (" + fp + ")\n");
}

}  // namespace
}  // namespace gyrocal::cli
