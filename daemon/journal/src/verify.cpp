// Journal::verify: the session's hash chain recomputed from the rows as stored (docs/daemon.md "The
// journal's chain"), inside one read snapshot. Every link is walked in seq order from link 0
// (the session's identity) to the head; the first that does not follow from the one before it
// is reported. A discarded row's place is held by its tombstone (chain_discarded): the place is
// accepted when the tombstone's bytes hash to what was linked there, the tombstone is itself a
// valid link after it, and what it discards is something the journal discards (a reading of a
// run not committed before the discard). Anything else is the row removed (issue 30 item 1).

#include <algorithm>
#include <map>
#include <utility>

#include "chain.hpp"
#include "signing.hpp"

namespace gyrocal::journal::detail {

namespace {

// A discarded row as its tombstone (a chain_discarded row) describes it.
struct Tombstone {
    std::int64_t id = 0;
    std::string table;  // the table the discarded row was in
    std::int64_t rowid = 0;
    std::int64_t seq = 0;  // the place it keeps
    std::string hash;
    std::optional<std::string> bytes;  // nullopt when discarded under schema 4
    std::string reason;
    std::optional<std::int64_t> own_seq;  // the tombstone's own link; nullopt when it has none
};

// One link as stored: a row of a chained table (a tombstone's own link included), or the place
// of a discarded row, held by its tombstone.
struct StoredLink {
    enum class Kind { row, tombstone, place };
    std::int64_t seq = 0;
    std::string table;
    std::int64_t rowid = 0;
    std::string key;
    std::optional<std::string> hash;   // null when the row has no hash
    std::optional<std::string> bytes;  // nullopt for a place whose content was not kept
    Kind kind = Kind::row;
    std::size_t tombstone = 0;  // tombstone and place: index into the tombstones
};

class Verifier {
  public:
    Verifier(sqlite3* db, const std::filesystem::path& path, std::string_view session_id,
             const std::optional<PublicKey>& trusted)
        : db_(db), path_(path), session_(session_id), trusted_(trusted) {
        report_.session_id = session_;
        report_.trusted_given = trusted.has_value();
    }

    ChainReport run();

  private:
    ChainReport bad(std::string table, std::int64_t rowid, std::string key,
                    std::optional<std::int64_t> seq, ChainReport::Problem problem,
                    std::string detail, std::int64_t missing = 0) {
        report_.first_bad = ChainReport::BadRow{std::move(table), rowid,   std::move(key),   seq,
                                                problem,          missing, std::move(detail)};
        report_.discards.clear();
        return report_;
    }
    // The row a tombstone names, reported removed.
    ChainReport removed(const Tombstone& t, const std::string& detail) {
        return bad(t.table, t.rowid, std::to_string(t.rowid), t.seq, ChainReport::Problem::removed,
                   "it was deleted, and " + detail, t.seq);
    }
    std::string tombstone_name(const Tombstone& t) const {
        return "its tombstone (chain_discarded row " + std::to_string(t.id) +
               (t.own_seq ? ", chain " + std::to_string(*t.own_seq) : std::string{}) + ")";
    }
    // A problem found at a link: a tombstone's own link or a place that does not hold is the
    // row it names removed; any other row is reported as it is.
    ChainReport bad_link(const StoredLink& l, ChainReport::Problem problem,
                         const std::string& detail) {
        if (l.kind == StoredLink::Kind::tombstone) {
            const Tombstone& t = tombstones_[l.tombstone];
            return removed(t, tombstone_name(t) + " is no link of the chain: " + detail);
        }
        if (l.kind == StoredLink::Kind::place && problem == ChainReport::Problem::altered) {
            const Tombstone& t = tombstones_[l.tombstone];
            return removed(t, tombstone_name(t) + " does not hold what chain " +
                                  std::to_string(t.seq) + " linked");
        }
        return bad(l.table, l.rowid, l.key, l.seq, problem, detail);
    }

    void collect();
    std::optional<ChainReport> walk();
    std::optional<ChainReport> check_signed_head(std::int64_t seq, const std::string& hash);
    std::optional<ChainReport> check_last_head();
    std::optional<ChainReport> check_discard(const Tombstone& t);

    sqlite3* db_;
    const std::filesystem::path& path_;
    std::string session_;
    std::optional<PublicKey> trusted_;
    std::map<std::int64_t, SignedHead> heads_;
    ChainReport report_;
    std::string genesis_;
    std::int64_t head_seq_ = 0;
    std::string head_hash_;
    std::vector<Tombstone> tombstones_;
    std::vector<StoredLink> links_;
    std::optional<StoredLink> unlinked_;             // a row without a link
    std::optional<std::size_t> unlinked_tombstone_;  // a tombstone without one
    std::string last_hash_;
    std::int64_t last_seq_ = 0;
};

void Verifier::collect() {
    std::map<std::int64_t, std::size_t> by_id;
    {
        Statement s(db_, path_,
                    "SELECT id, table_name, row_id, discarded_seq, discarded_hash, "
                    "discarded_bytes, reason, chain_seq FROM chain_discarded WHERE session_id = ? "
                    "ORDER BY id");
        s.text(1, session_);
        while (s.step()) {
            Tombstone t;
            t.id = s.column_integer(0);
            t.table = s.column_text(1);
            t.rowid = s.column_integer(2);
            t.seq = s.column_integer(3);
            t.hash = s.column_text(4);
            if (!s.is_null(5)) {
                t.bytes = s.column_value(5).bytes;  // a blob, or whatever was put there
            }
            t.reason = s.column_text(6);
            t.own_seq = s.column_opt_integer(7);
            by_id[t.id] = tombstones_.size();
            tombstones_.push_back(std::move(t));
        }
    }
    for (std::size_t i = 0; i < kChainTables.size(); ++i) {
        const ChainTable& t = kChainTables[i];
        const bool is_tombstone = i == kTombstones;
        Statement s(db_, path_,
                    std::string{"SELECT rowid, "} + t.key + ", chain_seq, chain_hash, " +
                        (std::string_view{t.name} == "runs" ? "state = 'committed'" : "1") + ", " +
                        t.columns + " FROM " + t.name + " WHERE session_id = ?");
        s.text(1, session_);
        const auto names = split_columns(t.columns);
        while (s.step()) {
            StoredLink l;
            l.table = t.name;
            l.rowid = s.column_integer(0);
            l.key = s.column_text(1);
            if (!s.is_null(3)) {
                l.hash = s.column_text(3);
            }
            l.bytes = row_bytes(t.name, names, s, 5);
            if (is_tombstone) {
                const auto found = by_id.find(l.rowid);
                if (found == by_id.end()) {
                    continue;  // not in the snapshot's first read: cannot happen in one snapshot
                }
                l.kind = StoredLink::Kind::tombstone;
                l.tombstone = found->second;
            }
            if (s.is_null(2)) {
                // A run is linked when it is committed; a started one has no link yet.
                if (is_tombstone && !unlinked_tombstone_) {
                    unlinked_tombstone_ = l.tombstone;
                } else if (!is_tombstone && s.column_integer(4) != 0 && !unlinked_) {
                    unlinked_ = std::move(l);
                }
                continue;
            }
            l.seq = s.column_integer(2);
            links_.push_back(std::move(l));
        }
    }
    for (std::size_t i = 0; i < tombstones_.size(); ++i) {
        const Tombstone& t = tombstones_[i];
        StoredLink l;
        l.seq = t.seq;
        l.table = t.table;
        l.rowid = t.rowid;
        l.key = std::to_string(t.rowid);
        l.hash = t.hash;
        l.bytes = t.bytes;
        l.kind = StoredLink::Kind::place;
        l.tombstone = i;
        links_.push_back(std::move(l));
    }
    std::stable_sort(links_.begin(), links_.end(),
                     [](const StoredLink& a, const StoredLink& b) { return a.seq < b.seq; });
}

// Walks the links from link 0; nullopt when every one follows from the one before it.
std::optional<ChainReport> Verifier::walk() {
    std::string previous = genesis_;
    std::int64_t expected = 1;
    if (auto r = check_signed_head(0, previous)) {
        return r;
    }
    const auto matches = [&](const StoredLink& l) {
        // A place whose content was not kept (schema 4) is taken at its stored hash.
        return l.hash && (!l.bytes || chain_link(previous, *l.bytes) == *l.hash);
    };
    for (std::size_t i = 0; i < links_.size();) {
        const StoredLink& l = links_[i];
        if (l.seq < expected) {
            return bad_link(l, ChainReport::Problem::added,
                            l.seq < 1 ? "chain " + std::to_string(l.seq) + " is no link number"
                                      : "a second row with chain " + std::to_string(l.seq));
        }
        if (l.seq > expected) {
            const std::int64_t last_missing = l.seq - 1;
            return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::removed,
                       (last_missing == expected
                            ? "chain " + std::to_string(expected) + " before it is missing"
                            : "chains " + std::to_string(expected) + " to " +
                                  std::to_string(last_missing) + " before it are missing"),
                       expected);
        }
        if (l.seq > head_seq_) {
            return bad_link(l, ChainReport::Problem::added,
                            "chain " + std::to_string(l.seq) +
                                " is beyond the session's head (chain " +
                                std::to_string(head_seq_) + ")");
        }
        // Rows sharing this seq: the one that links is kept, any other was added.
        std::size_t end = i + 1;
        while (end < links_.size() && links_[end].seq == l.seq) {
            ++end;
        }
        std::size_t good = end;
        for (std::size_t k = i; k < end && good == end; ++k) {
            if (matches(links_[k])) {
                good = k;
            }
        }
        if (good == end) {
            return bad_link(l, ChainReport::Problem::altered,
                            l.hash ? "its content no longer matches its hash" : "it has no hash");
        }
        if (end - i > 1) {
            const StoredLink& other = links_[good == i ? i + 1 : i];
            return bad_link(other, ChainReport::Problem::added,
                            "a second row with chain " + std::to_string(other.seq));
        }
        previous = *links_[good].hash;
        if (auto r = check_signed_head(l.seq, previous)) {
            return r;
        }
        ++expected;
        ++report_.rows;
        i = end;
    }
    last_seq_ = expected - 1;
    last_hash_ = previous;
    return std::nullopt;
}

// Issue 30 item 2: the head signed at `seq`, if any, checked against the chain's own hash
// there. A forger who rewrites a row and recomputes every hash without the key is named at the
// first signed head at or after the row: its signature holds the hash the chain had.
std::optional<ChainReport> Verifier::check_signed_head(std::int64_t seq, const std::string& hash) {
    const auto found = heads_.find(seq);
    if (found == heads_.end()) {
        return std::nullopt;
    }
    const SignedHead& h = found->second;
    if (const std::string why = check_head(session_, h, hash, trusted_); !why.empty()) {
        return bad("chain_heads", seq, "'" + session_ + "'", seq, ChainReport::Problem::signature,
                   why);
    }
    if (!report_.signed_from) {
        report_.signed_from = seq;
    }
    ++report_.signed_heads;
    if (std::find(report_.signing_keys.begin(), report_.signing_keys.end(), h.fingerprint) ==
        report_.signing_keys.end()) {
        report_.signing_keys.push_back(h.fingerprint);
    }
    return std::nullopt;
}

// Once any head is signed, every later one is: the session's head must be signed too, and no
// signed head may lie beyond it (links removed from the end, or heads made up).
std::optional<ChainReport> Verifier::check_last_head() {
    if (heads_.empty()) {
        return std::nullopt;
    }
    const SignedHead& last = heads_.rbegin()->second;
    if (last.seq > head_seq_) {
        return bad("chain_heads", last.seq, "'" + session_ + "'", last.seq,
                   ChainReport::Problem::signature,
                   "a head signed at chain " + std::to_string(last.seq) +
                       " lies beyond the session's head (chain " + std::to_string(head_seq_) +
                       "): the links after it were removed");
    }
    if (last.seq < head_seq_) {
        return bad("chain_heads", head_seq_, "'" + session_ + "'", head_seq_,
                   ChainReport::Problem::signature,
                   "the session's head is not signed; the last signed head is chain " +
                       std::to_string(last.seq) +
                       ", so the links after it were added without "
                       "the station key");
    }
    return std::nullopt;
}

// What the journal discards (Journal::discard_uncommitted_run): a reading, of a run not
// committed before the discard, its tombstone linked after it and holding its bytes. A
// tombstone made up for anything else is the row removed.
std::optional<ChainReport> Verifier::check_discard(const Tombstone& t) {
    if (t.own_seq && *t.own_seq <= t.seq) {
        return removed(t, tombstone_name(t) + " comes before the place it holds (chain " +
                              std::to_string(t.seq) + ")");
    }
    if (t.table != kChainTables[kReadings].name) {
        return removed(t, "no " + t.table +
                              " row is ever discarded (only the readings of a run that was not "
                              "committed are)");
    }
    if (!t.bytes) {
        return std::nullopt;  // schema 4 kept no bytes: its seq and hash are all there is
    }
    const auto row = decode_chain_bytes(*t.bytes);
    const auto is = [&](std::string_view name, char tag, const std::string& value) {
        const ChainValue* v = row ? row->column(name) : nullptr;
        return v != nullptr && v->tag == tag && v->bytes == value;
    };
    if (!row || row->table != t.table || !is("id", 'I', std::to_string(t.rowid)) ||
        !is("session_id", 'T', session_) || !is("chain_seq", 'I', std::to_string(t.seq))) {
        return removed(t, tombstone_name(t) + " does not hold " + t.table + " row " +
                              std::to_string(t.rowid) + " of this session at chain " +
                              std::to_string(t.seq));
    }
    const ChainValue* run_key = row->column("run_key");
    if (run_key == nullptr || run_key->tag != 'T') {
        return removed(t, tombstone_name(t) + " names no run");
    }
    Statement s(db_, path_,
                "SELECT chain_seq FROM runs WHERE session_id = ? AND run_key = ? AND chain_seq "
                "IS NOT NULL");
    s.text(1, session_).text(2, run_key->bytes);
    if (s.step()) {
        const std::int64_t committed = s.column_integer(0);
        if (committed > t.seq && t.own_seq && committed < *t.own_seq) {
            return removed(t, "its run '" + run_key->bytes + "' was committed (chain " +
                                  std::to_string(committed) +
                                  ") before it was discarded: a committed run's readings are "
                                  "kept");
        }
    }
    return std::nullopt;
}

ChainReport Verifier::run() {
    const std::string session_key = "'" + session_ + "'";
    {
        Statement s(db_, path_,
                    "SELECT chain_genesis, chain_head_seq, chain_head_hash FROM sessions "
                    "WHERE id = ?");
        s.text(1, session_);
        if (!s.step()) {
            fail(Errc::invalid_state, prefix(path_) + "no session '" + session_ + "'");
        }
        genesis_ = s.column_text(0);
        head_seq_ = s.column_integer(1);
        head_hash_ = s.column_text(2);
    }
    if (session_genesis(db_, path_, session_) != genesis_) {
        return bad("sessions", 0, session_key, 0, ChainReport::Problem::altered,
                   "its identity (files, snapshots, instrument, customer, laboratory) no "
                   "longer matches the start of its chain");
    }
    heads_ = signed_heads(db_, path_, session_);
    collect();
    if (auto r = walk()) {
        return *r;
    }
    if (unlinked_tombstone_) {
        const Tombstone& t = tombstones_[*unlinked_tombstone_];
        return removed(t, tombstone_name(t) + " has no link in the chain");
    }
    // The places, in chain order, each accepted only for what the journal discards.
    std::vector<const Tombstone*> by_seq;
    for (const auto& t : tombstones_) {
        by_seq.push_back(&t);
    }
    std::stable_sort(by_seq.begin(), by_seq.end(),
                     [](const Tombstone* a, const Tombstone* b) { return a->seq < b->seq; });
    for (const Tombstone* t : by_seq) {
        if (auto r = check_discard(*t)) {
            return *r;
        }
        report_.discards.push_back(
            {t->table, t->rowid, t->seq, t->own_seq.value_or(0), t->reason, t->bytes.has_value()});
    }
    report_.discarded = static_cast<std::int64_t>(report_.discards.size());
    if (unlinked_) {
        return bad(unlinked_->table, unlinked_->rowid, unlinked_->key, std::nullopt,
                   ChainReport::Problem::added, "it has no link in the chain");
    }
    if (last_seq_ != head_seq_ || last_hash_ != head_hash_) {
        return bad("sessions", 0, session_key, head_seq_, ChainReport::Problem::head_mismatch,
                   last_seq_ < head_seq_
                       ? "the session's head is chain " + std::to_string(head_seq_) +
                             " but its rows end at chain " + std::to_string(last_seq_) +
                             " (the rows after it were removed)"
                       : "the session's head hash is not chain " + std::to_string(last_seq_) + "'s",
                   head_seq_);
    }
    if (auto r = check_last_head()) {
        return *r;
    }
    return report_;
}

}  // namespace

ChainReport verify_chain(sqlite3* db, const std::filesystem::path& path,
                         std::string_view session_id, const std::optional<PublicKey>& trusted) {
    const ReadSnapshot snapshot(db, path);
    return Verifier(db, path, session_id, trusted).run();
}

}  // namespace gyrocal::journal::detail
