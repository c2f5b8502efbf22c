#pragma once
// The journal's tables as the archive copies them (issue 26 item 1; migrations/001_initial.sql):
// each one's columns in the journal (the same names in PostgreSQL, after station_id and
// journal_id), how a copy of one of its rows is keyed in PostgreSQL, and how rows are picked for
// a session's next copy. Private to archive/; the copier and the verifier walk the same list.

#include <array>
#include <string_view>

namespace gyrocal::archive::detail {

enum class Scope {
    journal,   // one set per journal (station_keys)
    session,   // the session row itself
    once,      // written once when the session starts (procedure_files)
    chained,   // a link of the session's chain: copied by chain_seq above the high-water mark
    mutable_,  // updated in place by the journal (runs, results, the draft certificate)
    heads,     // chain_heads: appended, keyed by head_seq
};

struct TableSpec {
    std::string_view name;
    std::string_view columns;  // the journal's columns, in its order
    std::string_view key;      // PostgreSQL's conflict target after station_id, journal_id
    Scope scope;
};

inline constexpr std::array<TableSpec, 14> kTables{{
    {"sessions",
     "id, state, station_file, station_sha256, station_snapshot, procedure_file, "
     "procedure_sha256, procedure_snapshot, instrument_model, instrument_serial, operator, "
     "unattended, created_at, updated_at, state_reason, broken_reason, instrument_manufacturer, "
     "customer_name, customer_address, laboratory_file, laboratory_snapshot, overrides, "
     "language, chain_genesis, chain_head_seq, chain_head_hash",
     "id", Scope::session},
    {"procedure_files", "session_id, ord, name, sha256, text", "session_id, ord", Scope::once},
    {"events",
     "id, session_id, seq, kind, reason, station_time_s, wall_time, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"runs",
     "session_id, run_key, run_index, state, started_at, committed_at, end_station_time_s, "
     "chain_seq, chain_hash",
     "session_id, run_key", Scope::mutable_},
    {"readings",
     "id, session_id, run_key, reading_index, trigger_id, station_time_s, host_time, item, "
     "repeat, rate_deg_s, pointing, point_deg, t_s, table_deg, gyro_counts, gyro_deg, "
     "temperature_c, humidity_pct, flags, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"flags", "id, session_id, run_key, code, message, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"device_stats",
     "id, session_id, run_key, role, device, requests, errors, timeouts, retries, reconnects, "
     "frames_lost, frames_duplicate, frames_late, garbage, bad_checksums, last_error, chain_seq, "
     "chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"issued_certificates",
     "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, "
     "replaces, correction, reason, pdf, xml, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"chain_discarded",
     "id, session_id, table_name, row_id, discarded_seq, discarded_hash, discarded_bytes, "
     "reason, discarded_at, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"static_chunks",
     "id, session_id, run_key, record, segment, chunk, first_sample, samples, rate_hz, t0_s, "
     "counts, host_time, chain_seq, chain_hash",
     "session_id, chain_seq", Scope::chained},
    {"station_keys", "fingerprint, public_key, recorded_at", "fingerprint", Scope::journal},
    {"chain_heads", "session_id, head_seq, head_hash, key_fingerprint, signature, signed_at",
     "session_id, head_seq", Scope::heads},
    {"results", "session_id, results_json", "session_id", Scope::mutable_},
    {"certificates", "session_id, pdf, xml", "session_id", Scope::mutable_},
}};

}  // namespace gyrocal::archive::detail
