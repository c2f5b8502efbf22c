#pragma once
// The session's hash chain (issue 12, ISO/IEC 17025 7.5; docs/daemon.md "The journal's chain"),
// private to daemon/journal: which tables are chained and how their rows are encoded, link 0 (the
// session's identity), linking a row as it is written, and recomputing the whole chain
// (Journal::verify). Called inside the transaction (or read snapshot) of the Journal member that
// uses them, on that Journal's thread.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal::detail {

// A chained table: every column but chain_hash, in the order they are encoded, and how a row is
// named in a report.
struct ChainTable {
    const char* name;
    const char* columns;
    const char* key;  // an SQL expression
};
inline constexpr std::array<ChainTable, 8> kChainTables{{
    {"events", "id, session_id, seq, kind, reason, station_time_s, wall_time, chain_seq",
     "CAST(id AS TEXT)"},
    {"readings",
     "id, session_id, run_key, reading_index, trigger_id, station_time_s, host_time, item, "
     "repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, gyro_counts, gyro_deg, "
     "temperature_c, humidity_pct, flags, chain_seq",
     "CAST(id AS TEXT)"},
    {"runs",
     "session_id, run_key, run_index, state, started_at, committed_at, end_station_time_s, "
     "chain_seq",
     "'''' || run_key || ''''"},
    {"flags", "id, session_id, run_key, code, message, chain_seq", "CAST(id AS TEXT)"},
    {"device_stats",
     "id, session_id, run_key, role, device, requests, errors, timeouts, retries, reconnects, "
     "frames_lost, frames_duplicate, frames_late, garbage, bad_checksums, last_error, chain_seq",
     "CAST(id AS TEXT)"},
    {"issued_certificates",
     "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, "
     "replaces, correction, reason, pdf, xml, chain_seq",
     "CAST(serial AS TEXT)"},
    // Schema 5 (issue 30 item 1): a discarded row's tombstone is a link of its own, made when
    // the row is discarded; its bytes hold the row's place (discarded_seq), its link
    // (discarded_hash), its canonical bytes (NULL when discarded under schema 4) and why.
    {"chain_discarded",
     "id, session_id, table_name, row_id, discarded_seq, discarded_hash, discarded_bytes, "
     "reason, discarded_at, chain_seq",
     "CAST(id AS TEXT)"},
    // Schema 7 (issue 27 item 1): a static record's chunk, its samples in the blob.
    {"static_chunks",
     "id, session_id, run_key, record, segment, chunk, first_sample, samples, rate_hz, t0_s, "
     "counts, host_time, chain_seq",
     "CAST(id AS TEXT)"},
}};
enum ChainTableIndex : std::size_t {
    kEvents,
    kReadings,
    kRuns,
    kFlags,
    kDeviceStats,
    kIssued,
    kTombstones,
    kStaticChunks,
};

// The names of a list of columns ("id, session_id, …").
std::vector<std::string> split_columns(std::string_view list);
// chain_bytes of the columns `names` of a statement's row, read from column `first` on.
std::string row_bytes(std::string_view table, const std::vector<std::string>& names,
                      const Statement& s, int first);

// chain_bytes read back: the table and each column's name and value; nullopt for bytes that
// are not a well-formed encoding.
struct DecodedRow {
    std::string table;
    std::vector<std::pair<std::string, ChainValue>> columns;
    const ChainValue* column(std::string_view name) const;  // nullptr when absent
};
std::optional<DecodedRow> decode_chain_bytes(std::string_view bytes);

// Link 0: chain_link(64 zeros, the session's identity); nullopt for an unknown session.
std::optional<std::string> session_genesis(sqlite3* db, const std::filesystem::path& path,
                                           std::string_view id);

// Sets the session's genesis and makes it the head (chain 0).
void start_chain(sqlite3* db, const std::filesystem::path& path, std::string_view id);

// Makes the row `rowid` of `table` the session's next link and moves the head to it; inside
// the transaction that wrote the row.
void link_row(sqlite3* db, const std::filesystem::path& path, ChainTableIndex table,
              std::int64_t rowid, std::string_view session_id);

// Discards the linked row `rowid` of `table` (a reading of a run never committed) without
// cutting the chain: the row keeps its place as a tombstone (chain_discarded) that holds its
// seq, its hash and its canonical bytes, and the tombstone is linked at the head, its hash over
// all that and `reason`. The caller deletes the row afterwards, in the same transaction.
void tombstone_row(sqlite3* db, const std::filesystem::path& path, ChainTableIndex table,
                   std::int64_t rowid, std::string_view session_id, std::string_view reason);

// Recomputes the session's chain inside one read snapshot (Journal::verify).
// Each signed head is checked as its seq is reached (signing.hpp check_head), with `trusted`
// when given.
ChainReport verify_chain(sqlite3* db, const std::filesystem::path& path,
                         std::string_view session_id, const std::optional<PublicKey>& trusted);

}  // namespace gyrocal::journal::detail
