#include "chain.hpp"

#include <charconv>
#include <utility>

#include "gyrocal/api/sha256.hpp"
#include "signing.hpp"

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
        case ChainReport::Problem::signature:
            return "signature fails";
    }
    return "?";
}

std::string ChainReport::describe() const {
    if (!first_bad) {
        std::string line = "journal chain of session " + session_id + ": " + std::to_string(rows) +
                           " rows, intact";
        // Issue 30 item 1: a removal is always named, a discard by the journal too.
        constexpr std::size_t kListed = 5;
        for (std::size_t i = 0; i < discards.size() && i < kListed; ++i) {
            const auto& d = discards[i];
            line += (i == 0 ? "; " + std::to_string(discards.size()) + " discarded: " : ", ") +
                    d.table + " row " + std::to_string(d.rowid) + " (chain " +
                    std::to_string(d.chain_seq) + (d.content_kept ? ")" : ", content not kept)");
        }
        if (discards.size() > kListed) {
            line += ", …";
        }
        // Issue 30 item 2: which key was trusted, and where the signatures begin; a chain
        // without them is never called signed.
        if (!signed_from) {
            return line + "; unsigned (no head is signed)";
        }
        line += *signed_from > 0 ? "; unsigned before chain " + std::to_string(*signed_from) +
                                       ", signed from it on"
                                 : std::string{"; signed"};
        line += " (" + std::to_string(signed_heads) + " heads) by ";
        for (std::size_t i = 0; i < signing_keys.size(); ++i) {
            line += (i == 0 ? "" : ", ") + grouped_fingerprint(signing_keys[i]);
        }
        return line + (trusted_given ? ", the key given" : ", as recorded in the journal");
    }
    const auto& b = *first_bad;
    std::string where = b.chain_seq
                            ? ((b.table == "sessions" && b.problem == Problem::head_mismatch) ||
                                       b.problem == Problem::signature
                                   ? "chain head "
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

}  // namespace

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
    note_head_moved(db, id);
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
    note_head_moved(db, session_id);
}

void tombstone_row(sqlite3* db, const std::filesystem::path& path, ChainTableIndex table,
                   std::int64_t rowid, std::string_view session_id, std::string_view reason) {
    const ChainTable& t = kChainTables[table];
    std::int64_t seq = 0;
    std::string hash;
    std::string bytes;
    {
        Statement s(db, path,
                    std::string{"SELECT chain_seq, chain_hash, "} + t.columns + " FROM " + t.name +
                        " WHERE rowid = ?");
        s.integer(1, rowid);
        if (!s.step() || s.is_null(0) || s.is_null(1)) {
            fail(Errc::invalid_state, prefix(path) + t.name + " row " + std::to_string(rowid) +
                                          " is no link of the chain; it has no place to keep");
        }
        seq = s.column_integer(0);
        hash = s.column_text(1);
        bytes = row_bytes(t.name, split_columns(t.columns), s, 2);
    }
    Statement s(db, path,
                "INSERT INTO chain_discarded (session_id, table_name, row_id, discarded_seq, "
                "discarded_hash, discarded_bytes, reason, discarded_at) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    s.text(1, session_id)
        .text(2, t.name)
        .integer(3, rowid)
        .integer(4, seq)
        .text(5, hash)
        .blob(6, std::vector<std::uint8_t>(bytes.begin(), bytes.end()))
        .text(7, reason)
        .text(8, utc_now());
    s.run();
    link_row(db, path, kTombstones, sqlite3_last_insert_rowid(db), session_id);
}

std::optional<DecodedRow> decode_chain_bytes(std::string_view bytes) {
    // One field: a tag, the length in decimal, ':' and that many bytes.
    const auto field = [&bytes](ChainValue& out) {
        if (bytes.empty() ||
            std::string_view{"TIRBN"}.find(bytes.front()) == std::string_view::npos) {
            return false;
        }
        out.tag = bytes.front();
        bytes.remove_prefix(1);
        const auto colon = bytes.find(':');
        std::size_t length = 0;
        if (colon == std::string_view::npos || colon == 0 ||
            std::from_chars(bytes.data(), bytes.data() + colon, length).ptr !=
                bytes.data() + colon ||
            bytes.size() - colon - 1 < length) {
            return false;
        }
        out.bytes = std::string{bytes.substr(colon + 1, length)};
        bytes.remove_prefix(colon + 1 + length);
        return true;
    };
    DecodedRow row;
    ChainValue table;
    if (!field(table) || table.tag != 'T') {
        return std::nullopt;
    }
    row.table = std::move(table.bytes);
    while (!bytes.empty()) {
        ChainValue name;
        ChainValue value;
        if (!field(name) || name.tag != 'T' || !field(value)) {
            return std::nullopt;
        }
        row.columns.emplace_back(std::move(name.bytes), std::move(value));
    }
    return row;
}

const ChainValue* DecodedRow::column(std::string_view name) const {
    for (const auto& [n, v] : columns) {
        if (n == name) {
            return &v;
        }
    }
    return nullptr;
}
}  // namespace detail

}  // namespace gyrocal::journal
