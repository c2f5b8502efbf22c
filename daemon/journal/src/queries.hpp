#pragma once
// The journal's statements over its tables (private to daemon/journal): the rows the Journal's
// writes insert or check, each linked into the session's chain where its table is chained
// (chain.hpp). journal.cpp holds the transactions around them and the rules of what may be
// written when; queries.cpp also holds the Journal's reads. Called inside the caller's
// transaction, on its Journal's thread.

#include <sqlite3.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/journal/journal.hpp"

namespace gyrocal::journal::detail {

// The sessions columns a SessionRecord is made of, in the order read and inserted.
inline constexpr const char* kSessionColumns =
    "id, state, station_file, station_sha256, station_snapshot, procedure_file, "
    "procedure_sha256, procedure_snapshot, instrument_model, instrument_serial, operator, "
    "unattended, created_at, updated_at, state_reason, broken_reason, instrument_manufacturer, "
    "customer_name, customer_address, laboratory_file, laboratory_snapshot, overrides, language";

// The issued_certificates columns an IssuedCertificate is made of, in the same order.
inline constexpr const char* kIssuedColumns =
    "serial, number, session_id, signatory, signatory_function, issued_by, issued_at, replaces, "
    "correction, reason, pdf, xml";

// nullopt for an unknown session.
std::optional<SessionState> session_state(sqlite3* db, const std::filesystem::path& path,
                                          std::string_view id);
// Throws Errc::invalid_state for an unknown session.
void require_session(sqlite3* db, const std::filesystem::path& path, std::string_view id);
// nullopt for a run not begun (or discarded).
std::optional<RunState> run_state(sqlite3* db, const std::filesystem::path& path,
                                  std::string_view id, std::string_view key);
// "run 'K' of session 'S'", for messages.
std::string describe_run(std::string_view id, std::string_view key);

// The session's next event (seq = the last + 1), chained; returns it as stored.
Event insert_event(sqlite3* db, const std::filesystem::path& path, std::string_view id,
                   EventKind kind, std::string_view reason, std::optional<double> station_time_s);
// Refuses to leave a final state; sets broken_reason with the state broken.
void update_state(sqlite3* db, const std::filesystem::path& path, std::string_view id,
                  SessionState state, std::string_view reason);
// A flag of a run (run_key) or between runs (nullopt), chained.
void insert_flag(sqlite3* db, const std::filesystem::path& path, std::string_view session_id,
                 std::optional<std::string_view> run_key, const analysis::Flag& flag);
// One device's statistics over a committed run, chained.
void insert_device_stats(sqlite3* db, const std::filesystem::path& path,
                         std::string_view session_id, std::string_view run_key,
                         const RunDeviceStats& d);

}  // namespace gyrocal::journal::detail
