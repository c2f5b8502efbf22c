#include "chain.hpp"

#include <algorithm>
#include <utility>

#include "gyrocal/api/sha256.hpp"

namespace gyrocal::journal {

std::string chain_bytes(std::string_view table,
                        const std::vector<std::pair<std::string, ChainValue>>& columns) {
    std::string out;
    const auto field = [&out](char tag, std::string_view bytes) {
        out += tag;
        out += std::to_string(bytes.size());
        out += ':';
        out += bytes;
    };
    field('T', table);
    for (const auto& [name, value] : columns) {
        field('T', name);
        field(value.tag, value.bytes);
    }
    return out;
}

std::string chain_link(std::string_view previous_hash, std::string_view bytes) {
    Sha256 h;
    h.update(previous_hash);
    h.update(bytes);
    return h.hex();
}

std::string_view to_string(ChainReport::Problem problem) {
    switch (problem) {
        case ChainReport::Problem::altered:
            return "altered";
        case ChainReport::Problem::removed:
            return "removed";
        case ChainReport::Problem::added:
            return "added";
        case ChainReport::Problem::head_mismatch:
            return "head mismatch";
    }
    return "?";
}

std::string ChainReport::describe() const {
    if (!first_bad) {
        return "journal chain of session " + session_id + ": " + std::to_string(rows) +
               " rows, intact";
    }
    const auto& b = *first_bad;
    std::string where =
        b.chain_seq ? (b.table == "sessions" && b.problem == Problem::head_mismatch ? "chain head "
                                                                                    : "chain ") +
                          std::to_string(*b.chain_seq)
                    : std::string{"no chain"};
    return b.table + " row " + b.key + " (" + where + "): " + std::string{to_string(b.problem)} +
           ": " + b.detail;
}

namespace detail {

namespace {

// The session's immutable identity: link 0 of its chain.
constexpr const char* kIdentityColumns =
    "id, station_file, station_sha256, station_snapshot, procedure_file, procedure_sha256, "
    "procedure_snapshot, instrument_model, instrument_serial, operator, unattended, created_at, "
    "instrument_manufacturer, customer_name, customer_address, laboratory_file, "
    "laboratory_snapshot, overrides, language";

const std::string kZeroHash(64, '0');

std::vector<std::string> split_columns(std::string_view list) {
    std::vector<std::string> out;
    while (!list.empty()) {
        const auto comma = list.find(',');
        std::string_view name = list.substr(0, comma);
        while (!name.empty() && name.front() == ' ') {
            name.remove_prefix(1);
        }
        out.emplace_back(name);
        list.remove_prefix(comma == std::string_view::npos ? list.size() : comma + 1);
    }
    return out;
}

// chain_bytes of the columns `names` of a statement's row, read from column `first` on.
std::string row_bytes(std::string_view table, const std::vector<std::string>& names,
                      const Statement& s, int first) {
    std::vector<std::pair<std::string, ChainValue>> columns;
    columns.reserve(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
        columns.emplace_back(names[i], s.column_value(first + static_cast<int>(i)));
    }
    return chain_bytes(table, columns);
}
// One link as stored: a row of a chained table, or the tombstone of a discarded reading.
struct StoredLink {
    std::int64_t seq = 0;
    std::string table;
    std::int64_t rowid = 0;
    std::string key;
    std::optional<std::string> hash;   // null when the row has no hash
    std::optional<std::string> bytes;  // nullopt for a tombstone
};

}  // namespace

std::optional<std::string> session_genesis(sqlite3* db, const std::filesystem::path& path,
                                           std::string_view id) {
    Statement s(db, path,
                std::string{"SELECT "} + kIdentityColumns + " FROM sessions WHERE id = ?");
    s.text(1, id);
    if (!s.step()) {
        return std::nullopt;
    }
    return chain_link(kZeroHash, row_bytes("sessions", split_columns(kIdentityColumns), s, 0));
}

void start_chain(sqlite3* db, const std::filesystem::path& path, std::string_view id) {
    const auto genesis = session_genesis(db, path, id);
    if (!genesis) {
        fail(Errc::invalid_state, prefix(path) + "no session '" + std::string{id} + "'");
    }
    Statement s(db, path,
                "UPDATE sessions SET chain_genesis = ?, chain_head_seq = 0, chain_head_hash = ? "
                "WHERE id = ?");
    s.text(1, *genesis).text(2, *genesis).text(3, id);
    s.run();
}

void link_row(sqlite3* db, const std::filesystem::path& path, ChainTableIndex table,
              std::int64_t rowid, std::string_view session_id) {
    const ChainTable& t = kChainTables[table];
    std::int64_t seq = 0;
    std::string previous;
    {
        Statement s(db, path, "SELECT chain_head_seq, chain_head_hash FROM sessions WHERE id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            fail(Errc::invalid_state,
                 prefix(path) + "no session '" + std::string{session_id} + "'");
        }
        seq = s.column_integer(0) + 1;
        previous = s.column_text(1);
    }
    {
        Statement s(db, path,
                    std::string{"UPDATE "} + t.name + " SET chain_seq = ? WHERE rowid = ?");
        s.integer(1, seq).integer(2, rowid);
        s.run();
    }
    std::string hash;
    {
        // Read back as stored, so the bytes are the ones verify() will read.
        Statement s(db, path,
                    std::string{"SELECT "} + t.columns + " FROM " + t.name + " WHERE rowid = ?");
        s.integer(1, rowid);
        if (!s.step()) {
            fail(Errc::io, prefix(path) + "cannot read back " + t.name + " row " +
                               std::to_string(rowid) + " to chain it");
        }
        hash = chain_link(previous, row_bytes(t.name, split_columns(t.columns), s, 0));
    }
    {
        Statement s(db, path,
                    std::string{"UPDATE "} + t.name + " SET chain_hash = ? WHERE rowid = ?");
        s.text(1, hash).integer(2, rowid);
        s.run();
    }
    Statement s(db, path,
                "UPDATE sessions SET chain_head_seq = ?, chain_head_hash = ? WHERE id = ?");
    s.integer(1, seq).text(2, hash).text(3, session_id);
    s.run();
}

ChainReport verify_chain(sqlite3* db, const std::filesystem::path& path,
                         std::string_view session_id) {
    const ReadSnapshot snapshot(db, path);
    ChainReport report;
    report.session_id = std::string{session_id};
    const std::string session_key = "'" + std::string{session_id} + "'";
    std::string genesis;
    std::int64_t head_seq = 0;
    std::string head_hash;
    {
        Statement s(db, path,
                    "SELECT chain_genesis, chain_head_seq, chain_head_hash FROM sessions "
                    "WHERE id = ?");
        s.text(1, session_id);
        if (!s.step()) {
            fail(Errc::invalid_state,
                 prefix(path) + "no session '" + std::string{session_id} + "'");
        }
        genesis = s.column_text(0);
        head_seq = s.column_integer(1);
        head_hash = s.column_text(2);
    }
    const auto bad = [&](std::string table, std::int64_t rowid, std::string key,
                         std::optional<std::int64_t> seq, ChainReport::Problem problem,
                         std::string detail, std::int64_t missing = 0) {
        report.first_bad = ChainReport::BadRow{std::move(table), rowid,   std::move(key),   seq,
                                               problem,          missing, std::move(detail)};
        return report;
    };
    if (session_genesis(db, path, session_id) != genesis) {
        return bad("sessions", 0, session_key, 0, ChainReport::Problem::altered,
                   "its identity (files, snapshots, instrument, customer, laboratory) no "
                   "longer matches the start of its chain");
    }

    std::vector<StoredLink> links;
    std::optional<StoredLink> unlinked;
    for (const auto& t : kChainTables) {
        const auto names = split_columns(t.columns);
        Statement s(db, path,
                    std::string{"SELECT rowid, "} + t.key + ", chain_seq, chain_hash, " +
                        (std::string_view{t.name} == "runs" ? "state = 'committed'" : "1") + ", " +
                        t.columns + " FROM " + t.name + " WHERE session_id = ?");
        s.text(1, session_id);
        while (s.step()) {
            StoredLink l;
            l.table = t.name;
            l.rowid = s.column_integer(0);
            l.key = s.column_text(1);
            if (!s.is_null(3)) {
                l.hash = s.column_text(3);
            }
            l.bytes = row_bytes(t.name, names, s, 5);
            if (s.is_null(2)) {
                // A run is linked when it is committed; a started one has no link yet.
                if (s.column_integer(4) != 0 && !unlinked) {
                    unlinked = std::move(l);
                }
                continue;
            }
            l.seq = s.column_integer(2);
            links.push_back(std::move(l));
        }
    }
    {
        Statement s(db, path,
                    "SELECT chain_seq, table_name, row_id, chain_hash FROM chain_discarded "
                    "WHERE session_id = ?");
        s.text(1, session_id);
        while (s.step()) {
            StoredLink l;
            l.seq = s.column_integer(0);
            l.table = s.column_text(1);
            l.rowid = s.column_integer(2);
            l.key = std::to_string(l.rowid);
            l.hash = s.column_text(3);
            links.push_back(std::move(l));
        }
    }
    std::stable_sort(links.begin(), links.end(),
                     [](const StoredLink& a, const StoredLink& b) { return a.seq < b.seq; });

    std::string previous = genesis;
    std::int64_t expected = 1;
    const auto matches = [&](const StoredLink& l) {
        return l.hash && (!l.bytes || chain_link(previous, *l.bytes) == *l.hash);
    };
    for (std::size_t i = 0; i < links.size();) {
        const StoredLink& l = links[i];
        if (l.seq < expected) {
            return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::added,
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
        if (l.seq > head_seq) {
            return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::added,
                       "chain " + std::to_string(l.seq) + " is beyond the session's head (chain " +
                           std::to_string(head_seq) + ")");
        }
        // Rows sharing this seq: the one that links is kept, any other was added.
        std::size_t end = i + 1;
        while (end < links.size() && links[end].seq == l.seq) {
            ++end;
        }
        std::size_t good = end;
        for (std::size_t k = i; k < end && good == end; ++k) {
            if (matches(links[k])) {
                good = k;
            }
        }
        if (good == end) {
            return bad(l.table, l.rowid, l.key, l.seq, ChainReport::Problem::altered,
                       l.hash ? "its content no longer matches its hash" : "it has no hash");
        }
        if (end - i > 1) {
            const StoredLink& other = links[good == i ? i + 1 : i];
            return bad(other.table, other.rowid, other.key, other.seq, ChainReport::Problem::added,
                       "a second row with chain " + std::to_string(other.seq));
        }
        if (!links[good].bytes) {
            ++report.discarded;
        }
        previous = *links[good].hash;
        ++expected;
        ++report.rows;
        i = end;
    }
    if (unlinked) {
        return bad(unlinked->table, unlinked->rowid, unlinked->key, std::nullopt,
                   ChainReport::Problem::added, "it has no link in the chain");
    }
    const std::int64_t last = expected - 1;
    if (last != head_seq || previous != head_hash) {
        return bad("sessions", 0, session_key, head_seq, ChainReport::Problem::head_mismatch,
                   last < head_seq
                       ? "the session's head is chain " + std::to_string(head_seq) +
                             " but its rows end at chain " + std::to_string(last) +
                             " (the rows after it were removed)"
                       : "the session's head hash is not chain " + std::to_string(last) + "'s",
                   head_seq);
    }
    return report;
}

}  // namespace detail

}  // namespace gyrocal::journal
