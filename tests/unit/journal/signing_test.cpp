// Signed chain heads (issue 30 item 2, ISO/IEC 17025 7.5): the station's Ed25519 key signs every
// head the journal commits, and verify names the first head whose signature fails. The forger
// here does what the issue says anyone who can write the file can do: rewrites a row and
// recomputes every hash, with an encoder of its own (the chain's format is public), but without
// the station's private key.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "chain_fixtures.hpp"
#include "gyrocal/api/sha256.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/journal/station_key.hpp"
#include "journal_fixtures.hpp"
#include "temp_file.hpp"

namespace gyrocal::journal {
namespace {

using gyrocal::test::open_ok;
using namespace chain_test;

// The chained tables and their columns, as docs/daemon.md "The journal's chain" lists them.
const std::vector<std::pair<std::string, std::string>> kTables{
    {"events", "id, session_id, seq, kind, reason, station_time_s, wall_time, chain_seq"},
    {"readings",
     "id, session_id, run_key, reading_index, trigger_id, station_time_s, host_time, item, "
     "repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, gyro_counts, gyro_deg, "
     "temperature_c, humidity_pct, flags, chain_seq"},
    {"runs",
     "session_id, run_key, run_index, state, started_at, committed_at, end_station_time_s, "
     "chain_seq"},
    {"flags", "id, session_id, run_key, code, message, chain_seq"},
    {"device_stats",
     "id, session_id, run_key, role, device, requests, errors, timeouts, retries, reconnects, "
     "frames_lost, frames_duplicate, frames_late, garbage, bad_checksums, last_error, chain_seq"},
    {"issued_certificates",
     "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, "
     "replaces, correction, reason, pdf, xml, chain_seq"},
};

struct Db {
    explicit Db(const std::filesystem::path& path) { sqlite3_open(path.c_str(), &db); }
    ~Db() { sqlite3_close(db); }
    Db(const Db&) = delete;
    Db& operator=(const Db&) = delete;
    sqlite3* db = nullptr;
};

// The forger's own encoder of one column (the format of chain_bytes, written from its docs).
ChainValue encode(sqlite3_stmt* s, int c) {
    switch (sqlite3_column_type(s, c)) {
        case SQLITE_INTEGER:
            return {'I', std::to_string(sqlite3_column_int64(s, c))};
        case SQLITE_FLOAT: {
            char buffer[64];
            const auto r =
                std::to_chars(buffer, buffer + sizeof buffer, sqlite3_column_double(s, c));
            return {'R', std::string(buffer, r.ptr)};
        }
        case SQLITE_TEXT:
            return {'T', reinterpret_cast<const char*>(sqlite3_column_text(s, c))};
        case SQLITE_BLOB:
            return {'B', std::string(static_cast<const char*>(sqlite3_column_blob(s, c)),
                                     static_cast<std::size_t>(sqlite3_column_bytes(s, c)))};
        default:
            return {'N', ""};
    }
}

std::vector<std::string> names_of(const std::string& list) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start < list.size()) {
        const auto comma = list.find(", ", start);
        out.push_back(list.substr(start, comma - start));
        start = comma == std::string::npos ? list.size() : comma + 2;
    }
    return out;
}

// Recomputes every link of session `id` from its genesis and sets the head: what a forger
// without the key does after rewriting a row.
void recompute_every_hash(const std::filesystem::path& path, const std::string& id) {
    Db d(path);
    std::vector<std::tuple<std::int64_t, std::string, std::int64_t>> links;  // seq, table, rowid
    for (const auto& [table, columns] : kTables) {
        sqlite3_stmt* s = nullptr;
        const std::string sql = "SELECT chain_seq, rowid FROM " + table +
                                " WHERE session_id = ? AND chain_seq IS NOT NULL";
        ASSERT_EQ(sqlite3_prepare_v2(d.db, sql.c_str(), -1, &s, nullptr), SQLITE_OK);
        sqlite3_bind_text(s, 1, id.c_str(), -1, SQLITE_TRANSIENT);
        while (sqlite3_step(s) == SQLITE_ROW) {
            links.emplace_back(sqlite3_column_int64(s, 0), table, sqlite3_column_int64(s, 1));
        }
        sqlite3_finalize(s);
    }
    std::sort(links.begin(), links.end());
    std::string previous =
        query_text(path, "SELECT chain_genesis FROM sessions WHERE id = '" + id + "'");
    for (const auto& [seq, table, rowid] : links) {
        const auto it = std::find_if(kTables.begin(), kTables.end(),
                                     [&](const auto& t) { return t.first == table; });
        const auto names = names_of(it->second);
        sqlite3_stmt* s = nullptr;
        const std::string sql = "SELECT " + it->second + " FROM " + table + " WHERE rowid = ?";
        ASSERT_EQ(sqlite3_prepare_v2(d.db, sql.c_str(), -1, &s, nullptr), SQLITE_OK);
        sqlite3_bind_int64(s, 1, rowid);
        ASSERT_EQ(sqlite3_step(s), SQLITE_ROW);
        std::vector<std::pair<std::string, ChainValue>> columns;
        for (std::size_t c = 0; c < names.size(); ++c) {
            columns.emplace_back(names[c], encode(s, static_cast<int>(c)));
        }
        sqlite3_finalize(s);
        previous = sha256_hex(previous + chain_bytes(table, columns));
        tamper(path, "UPDATE " + table + " SET chain_hash = '" + previous +
                         "' WHERE rowid = " + std::to_string(rowid));
    }
    tamper(path,
           "UPDATE sessions SET chain_head_hash = '" + previous + "' WHERE id = '" + id + "'");
}

// Each test installs its own key for the process's journals and takes it away after.
class JournalSigning : public ::testing::Test {
  protected:
    void SetUp() override {
        auto k = StationKey::create(dir_.path() / "station-key.pem");
        ASSERT_TRUE(k.ok()) << k.error().describe();
        key_ = std::make_shared<const StationKey>(std::move(k).value());
        set_station_key(key_);
    }
    void TearDown() override { set_station_key(nullptr); }

    test::TempDir dir_;
    std::shared_ptr<const StationKey> key_;
    std::filesystem::path path_ = dir_.path() / "journal.db";
};

// --- the key ----------------------------------------------------------------------------------

// RFC 8032 section 7.1, test 1: the public key, the empty message's signature; the fingerprint
// worked out with `echo -n d75a…511a | xxd -r -p | sha256sum`.
TEST(StationKey, VerifiesRfc8032TestOneAndFingerprintsItsRawPublicKey) {
    const std::string pub_hex = "d75a980182b10ab7d54bfed3c964073a0ee172f3daa62325af021a68f707511a";
    const std::string sig_hex =
        "e5564300c360ac729086e2cc806e828a84877f1eb8e5d974d873e065224901555fb8821590a33bacc61e3970"
        "1cf9b46bd25bf5f0595bbe24655141438e7a100b";
    const auto bytes = [](const std::string& hex) {
        std::string out;
        for (std::size_t i = 0; i < hex.size(); i += 2) {
            out += static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16));
        }
        return out;
    };
    PublicKey key{};
    const std::string raw = bytes(pub_hex);
    std::copy(raw.begin(), raw.end(), key.begin());
    EXPECT_TRUE(verify_signature(key, "", bytes(sig_hex)));
    EXPECT_FALSE(verify_signature(key, "x", bytes(sig_hex)));
    EXPECT_EQ(key_fingerprint(key),
              "21fe31dfa154a261626bf854046fd2271b7bed4b6abe45aa58877ef47f9721b9");
    EXPECT_EQ(grouped_fingerprint(key_fingerprint(key)),
              "SHA256:21fe31df a154a261 626bf854 046fd227 1b7bed4b 6abe45aa 58877ef4 7f9721b9");
}

TEST(StationKey, IsMadeMode0600NeverOverwrittenAndItsPublicHalfReadsBack) {
    test::TempDir dir;
    const auto file = dir.path() / "k.pem";
    auto made = StationKey::create(file);
    ASSERT_TRUE(made.ok()) << made.error().describe();
    struct stat st {};
    ASSERT_EQ(::stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777U, 0600U);
    const auto again = StationKey::create(file);
    ASSERT_FALSE(again.ok());
    EXPECT_NE(again.error().message.find("never overwritten"), std::string::npos);
    const auto pub = load_public_key(file.string() + ".pub");
    ASSERT_TRUE(pub.ok()) << pub.error().describe();
    EXPECT_EQ(pub.value(), made.value().public_key());
    const auto loaded = StationKey::load(file);
    ASSERT_TRUE(loaded.ok()) << loaded.error().describe();
    EXPECT_EQ(loaded.value().fingerprint(), made.value().fingerprint());
}

TEST(StationKey, AKeyFileOthersMayReadIsRefusedWithTheChmod) {
    test::TempDir dir;
    const auto file = dir.path() / "k.pem";
    ASSERT_TRUE(StationKey::create(file).ok());
    ASSERT_EQ(::chmod(file.c_str(), 0644), 0);
    const auto r = StationKey::load(file);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("(mode 0644); run: chmod 600 " + file.string()),
              std::string::npos)
        << r.error().message;
}

// Ed25519 at one signature per head: measured, so the cost per commit is a number.
TEST(StationKey, SigningAHeadCostsMicroseconds) {
    test::TempDir dir;
    auto key = StationKey::create(dir.path() / "k.pem");
    ASSERT_TRUE(key.ok());
    constexpr int kSignatures = 2000;
    const auto begun = std::chrono::steady_clock::now();
    for (int i = 0; i < kSignatures; ++i) {
        ASSERT_EQ(key.value().sign(head_message("s1", i, std::string(64, 'a'))).size(), 64U);
    }
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begun)
            .count() /
        kSignatures;
    std::printf("Ed25519: %.1f us per signed head\n", us);
    EXPECT_LT(us, 5000.0);  // a sanity bound on a loaded 2-core machine, not a benchmark
}

// --- signed heads -----------------------------------------------------------------------------

TEST_F(JournalSigning, ACleanSessionIsIntactAndSignedWithItsKeyNamed) {
    auto j = open_ok(path_);
    full_session(j);
    const auto r = verify_ok(j, "s1");
    ASSERT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.signed_from, 0);  // create_session signs link 0
    ASSERT_EQ(r.signing_keys.size(), 1U);
    EXPECT_EQ(r.signing_keys[0], key_->fingerprint());
    EXPECT_EQ(r.describe(), "journal chain of session s1: 15 rows, intact; signed (" +
                                std::to_string(r.signed_heads) + " heads) by " +
                                grouped_fingerprint(key_->fingerprint()) +
                                ", as recorded in the journal");
    // Every head written was signed: link 0, then one head per write transaction.
    EXPECT_EQ(query_text(path_, "SELECT COUNT(*) FROM chain_heads"),
              std::to_string(r.signed_heads));
    const auto given = j.verify("s1", key_->public_key());
    ASSERT_TRUE(given.ok());
    EXPECT_TRUE(given.value().ok()) << given.value().describe();
    EXPECT_NE(given.value().describe().find(", the key given"), std::string::npos);
    // The journal records the public key itself, raw: its SHA-256 is the fingerprint.
    EXPECT_EQ(query_text(path_, "SELECT lower(hex(public_key)) FROM station_keys"), [&] {
        std::string hex;
        char b[3];
        for (const auto byte : key_->public_key()) {
            std::snprintf(b, sizeof b, "%02x", byte);
            hex += b;
        }
        return hex;
    }());
}

TEST_F(JournalSigning, ARewrittenReadingWithEveryHashRecomputedIsNamedAtTheFirstHeadAfterIt) {
    auto j = open_ok(path_);
    full_session(j);
    const std::string seq =
        query_text(path_, "SELECT chain_seq FROM readings WHERE reading_index = 1");
    ASSERT_EQ(seq, "3");  // chain_fixtures.hpp: readings 0..2 are links 2-4
    tamper(path_, "UPDATE readings SET gyro_counts = 1002 WHERE reading_index = 1");
    recompute_every_hash(path_, "s1");
    // Without signatures this forgery passed (issue 30): the hashes alone agree again.
    set_station_key(nullptr);
    tamper(path_, "CREATE TABLE heads_aside AS SELECT * FROM chain_heads; DELETE FROM chain_heads");
    EXPECT_TRUE(verify_ok(j, "s1").ok());
    tamper(path_, "INSERT INTO chain_heads SELECT * FROM heads_aside");
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::signature);
    EXPECT_EQ(r.first_bad->table, "chain_heads");
    // One head per transaction: reading 1's commit moved the head to 3 and signed it.
    EXPECT_EQ(r.first_bad->chain_seq, 3);
    EXPECT_NE(r.describe().find("chain head 3): signature fails: the head signed there was"),
              std::string::npos)
        << r.describe();

    // A forger who also rewrites the signed hashes to the new ones: the signatures fail.
    tamper(path_,
           "UPDATE chain_heads SET head_hash = (SELECT chain_hash FROM readings WHERE chain_seq = "
           "chain_heads.head_seq) WHERE head_seq = 3");
    const auto r2 = verify_ok(j, "s1");
    ASSERT_FALSE(r2.ok());
    EXPECT_EQ(r2.first_bad->chain_seq, 3);
    EXPECT_NE(r2.first_bad->detail.find("its signature fails with key"), std::string::npos)
        << r2.describe();
}

TEST_F(JournalSigning, AForgedKeySubstitutedInTheJournalIsNamedWhenTheRealKeyIsGiven) {
    auto j = open_ok(path_);
    full_session(j);
    tamper(path_, "UPDATE readings SET gyro_counts = 1002 WHERE reading_index = 1");
    recompute_every_hash(path_, "s1");
    // The forger's own key re-signs every head and takes the station key's place.
    auto forged = StationKey::create(dir_.path() / "forged.pem");
    ASSERT_TRUE(forged.ok());
    const auto& f = forged.value();
    std::string pub_hex;
    for (const auto byte : f.public_key()) {
        char b[3];
        std::snprintf(b, sizeof b, "%02x", byte);
        pub_hex += b;
    }
    tamper(path_, "DELETE FROM station_keys; INSERT INTO station_keys VALUES ('" + f.fingerprint() +
                      "', x'" + pub_hex + "', '2024-01-01T00:00:00Z')");
    {
        Db d(path_);
        sqlite3_stmt* s = nullptr;
        ASSERT_EQ(sqlite3_prepare_v2(d.db, "SELECT head_seq FROM chain_heads", -1, &s, nullptr),
                  SQLITE_OK);
        std::vector<std::int64_t> seqs;
        while (sqlite3_step(s) == SQLITE_ROW) {
            seqs.push_back(sqlite3_column_int64(s, 0));
        }
        sqlite3_finalize(s);
        for (const auto seq : seqs) {
            // The chain's hash at seq: a row's, or the genesis at 0.
            std::string hash =
                seq == 0 ? query_text(path_, "SELECT chain_genesis FROM sessions") : "";
            for (const auto& [table, columns] : kTables) {
                if (hash.empty()) {
                    hash = query_text(path_, "SELECT chain_hash FROM " + table +
                                                 " WHERE chain_seq = " + std::to_string(seq));
                }
            }
            const std::string sig = f.sign(head_message("s1", seq, hash));
            std::string sig_hex;
            for (const char c : sig) {
                char b[3];
                std::snprintf(b, sizeof b, "%02x", static_cast<unsigned char>(c));
                sig_hex += b;
            }
            tamper(path_, "UPDATE chain_heads SET head_hash = '" + hash + "', key_fingerprint = '" +
                              f.fingerprint() + "', signature = x'" + sig_hex +
                              "' WHERE head_seq = " + std::to_string(seq));
        }
    }
    // With the journal alone the forgery holds, but the key it trusted is named: not the
    // station's fingerprint, the one every certificate carries.
    const auto alone = verify_ok(j, "s1");
    EXPECT_TRUE(alone.ok()) << alone.describe();
    EXPECT_NE(alone.describe().find(grouped_fingerprint(f.fingerprint())), std::string::npos);
    EXPECT_EQ(alone.describe().find(grouped_fingerprint(key_->fingerprint())), std::string::npos);
    // With the station's public key given out of band, the first head is named.
    const auto r = j.verify("s1", key_->public_key());
    ASSERT_TRUE(r.ok());
    ASSERT_FALSE(r.value().ok());
    EXPECT_EQ(r.value().first_bad->problem, ChainReport::Problem::signature);
    EXPECT_EQ(r.value().first_bad->chain_seq, 0);
    EXPECT_EQ(r.value().first_bad->detail,
              "signed with key " + grouped_fingerprint(f.fingerprint()) +
                  " as the journal records it, not with the key given (" +
                  grouped_fingerprint(key_->fingerprint()) + ")");
}

TEST_F(JournalSigning, LinksAddedAfterTheLastSignedHeadWithoutTheKeyAreNamed) {
    auto j = open_ok(path_);
    full_session(j);
    // A writer without the key (a copy of the program, the key taken away) adds an event.
    set_station_key(nullptr);
    ASSERT_TRUE(j.append_event("s1", EventKind::step, "added", 61.0).ok());
    const auto r = verify_ok(j, "s1");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.first_bad->problem, ChainReport::Problem::signature);
    EXPECT_EQ(r.first_bad->chain_seq, kLinks + 1);
    EXPECT_NE(r.first_bad->detail.find("the session's head is not signed"), std::string::npos);
}

TEST_F(JournalSigning, AChainWrittenBeforeTheKeyIsUnsignedBeforeTheFirstSignedHeadNeverSigned) {
    set_station_key(nullptr);
    auto j = open_ok(path_);
    full_session(j);
    const auto unsigned_report = verify_ok(j, "s1");
    ASSERT_TRUE(unsigned_report.ok());
    EXPECT_EQ(unsigned_report.describe(),
              "journal chain of session s1: 15 rows, intact; unsigned (no head is signed)");
    set_station_key(key_);
    ASSERT_TRUE(j.append_event("s1", EventKind::step, "after the key", 61.0).ok());
    const auto r = verify_ok(j, "s1");
    ASSERT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.signed_from, kLinks + 1);
    EXPECT_NE(r.describe().find("intact; unsigned before chain 16, signed from it on (1 heads)"),
              std::string::npos)
        << r.describe();
    EXPECT_EQ(r.describe().find("; signed ("), std::string::npos);
}

TEST_F(JournalSigning, MigratingASchema5JournalSignsEachSessionsHeadAsItStands) {
    set_station_key(nullptr);
    {
        auto j = open_ok(path_);
        full_session(j);
    }
    // Back to schema 5, as a journal written before signing was.
    tamper(path_,
           "DROP TABLE chain_heads; DROP TABLE station_keys; DROP TABLE static_chunks; "
           "PRAGMA user_version = 5");
    set_station_key(key_);
    auto j = open_ok(path_);
    EXPECT_EQ(j.schema_version().value(), kSchemaVersion);
    const auto r = verify_ok(j, "s1");
    ASSERT_TRUE(r.ok()) << r.describe();
    EXPECT_EQ(r.signed_from, kLinks);
    EXPECT_EQ(r.signed_heads, 1);
}

}  // namespace
}  // namespace gyrocal::journal
