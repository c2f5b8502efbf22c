#include "signing.hpp"

#include <mutex>
#include <set>
#include <utility>

#include "sqlite.hpp"

namespace gyrocal::journal::detail {

namespace {

// The sessions each open transaction moved, by connection. A connection is used by one thread
// at a time, but several connections (the daemon's, each session's) commit at once.
std::mutex& notes_mutex() {
    static std::mutex m;
    return m;
}
std::map<sqlite3*, std::set<std::string>>& notes() {
    static std::map<sqlite3*, std::set<std::string>> n;
    return n;
}

bool has_table(sqlite3* db, const std::filesystem::path& path, const char* name) {
    Statement s(db, path, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
    s.text(1, name);
    return s.step();
}

std::string hex_of(std::string_view bytes) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string out;
    for (const char c : bytes) {
        const auto b = static_cast<unsigned char>(c);
        out += kDigits[b >> 4U];
        out += kDigits[b & 15U];
    }
    return out;
}

}  // namespace

void note_head_moved(sqlite3* db, std::string_view session_id) {
    const std::lock_guard lock(notes_mutex());
    notes()[db].emplace(session_id);
}

void forget_moved_heads(sqlite3* db) {
    const std::lock_guard lock(notes_mutex());
    notes().erase(db);
}

void sign_moved_heads(sqlite3* db, const std::filesystem::path& path) {
    std::set<std::string> sessions;
    {
        const std::lock_guard lock(notes_mutex());
        const auto found = notes().find(db);
        if (found == notes().end()) {
            return;
        }
        sessions = std::move(found->second);
        notes().erase(found);
    }
    const auto key = station_key();
    if (!key || !has_table(db, path, "chain_heads")) {
        return;  // no key, or a migration to a schema before 6: committed unsigned
    }
    {
        const auto& pub = key->public_key();
        Statement s(db, path,
                    "INSERT OR IGNORE INTO station_keys (fingerprint, public_key, recorded_at) "
                    "VALUES (?, ?, ?)");
        s.text(1, key->fingerprint())
            .blob(2, std::vector<std::uint8_t>(pub.begin(), pub.end()))
            .text(3, utc_now());
        s.run();
    }
    for (const auto& id : sessions) {
        std::int64_t seq = 0;
        std::string hash;
        {
            Statement s(db, path,
                        "SELECT chain_head_seq, chain_head_hash FROM sessions WHERE id = ?");
            s.text(1, id);
            if (!s.step()) {
                continue;
            }
            seq = s.column_integer(0);
            hash = s.column_text(1);
        }
        const std::string signature = key->sign(head_message(id, seq, hash));
        if (signature.empty()) {
            fail(Errc::fault, prefix(path) + "cannot sign chain head " + std::to_string(seq) +
                                  " of session '" + id + "' with the station key");
        }
        Statement s(db, path,
                    "INSERT OR REPLACE INTO chain_heads (session_id, head_seq, head_hash, "
                    "key_fingerprint, signature, signed_at) VALUES (?, ?, ?, ?, ?, ?)");
        s.text(1, id)
            .integer(2, seq)
            .text(3, hash)
            .text(4, key->fingerprint())
            .blob(5, std::vector<std::uint8_t>(signature.begin(), signature.end()))
            .text(6, utc_now());
        s.run();
    }
}

std::map<std::int64_t, SignedHead> signed_heads(sqlite3* db, const std::filesystem::path& path,
                                                std::string_view session_id) {
    std::map<std::int64_t, SignedHead> out;
    if (!has_table(db, path, "chain_heads")) {
        return out;
    }
    Statement s(db, path,
                "SELECT h.head_seq, h.head_hash, h.key_fingerprint, h.signature, k.public_key "
                "FROM chain_heads h LEFT JOIN station_keys k ON k.fingerprint = "
                "h.key_fingerprint WHERE h.session_id = ? ORDER BY h.head_seq");
    s.text(1, session_id);
    while (s.step()) {
        SignedHead h;
        h.seq = s.column_integer(0);
        h.hash = s.column_text(1);
        h.fingerprint = s.column_text(2);
        const auto sig = s.column_blob(3);
        h.signature.assign(sig.begin(), sig.end());
        if (!s.is_null(4)) {
            const auto raw = s.column_blob(4);
            if (raw.size() == PublicKey{}.size()) {
                PublicKey k{};
                std::copy(raw.begin(), raw.end(), k.begin());
                h.recorded_key = k;
            }
        }
        out.emplace(h.seq, std::move(h));
    }
    return out;
}

std::string check_head(std::string_view session_id, const SignedHead& h,
                       std::string_view chain_hash, const std::optional<PublicKey>& trusted) {
    const std::string signer = grouped_fingerprint(h.fingerprint);
    if (trusted) {
        const std::string given = key_fingerprint(*trusted);
        if (h.fingerprint != given) {
            return "signed with key " + signer +
                   " as the journal records it, not with the key given (" +
                   grouped_fingerprint(given) + ")";
        }
    } else if (!h.recorded_key) {
        return "signed with key " + signer + ", which the journal does not record";
    } else if (key_fingerprint(*h.recorded_key) != h.fingerprint) {
        return "the journal's key " + signer + " is not the key it records under that name (" +
               grouped_fingerprint(key_fingerprint(*h.recorded_key)) + ")";
    }
    const PublicKey& key = trusted ? *trusted : *h.recorded_key;
    if (!verify_signature(key, head_message(session_id, h.seq, h.hash), h.signature)) {
        return "its signature fails with key " + signer + " (signature " +
               hex_of(h.signature).substr(0, 16) + "…)";
    }
    if (h.hash != chain_hash) {
        return "the head signed there was " + h.hash.substr(0, 16) + "…, the chain's is " +
               std::string{chain_hash.substr(0, 16)} +
               "… (the chain was rewritten after it was signed)";
    }
    return {};
}

}  // namespace gyrocal::journal::detail
