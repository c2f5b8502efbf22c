// The Journal's opening and its writes: each write one transaction that checks what the
// journal holds, writes its rows (queries.hpp) and links them into the session's chain
// (chain.hpp). The SQLite wrapper is sqlite.hpp, the schema and its migrations schema.cpp, the
// reads queries.cpp.

#include "gyrocal/journal/journal.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <utility>

#include "chain.hpp"
#include "identity.hpp"
#include "queries.hpp"
#include "schema.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal {

using namespace detail;

std::string utc_now() {
    const auto now = std::chrono::system_clock::now();
    const auto ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() %
        1000;
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    std::tm tm{};
    gmtime_r(&t, &tm);
    std::array<char, 64> buf{};
    std::snprintf(buf.data(), buf.size(), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                  static_cast<int>(ms));
    return buf.data();
}

void Journal::Closer::operator()(sqlite3* db) const {
    sqlite3_close_v2(db);
}

Journal::Journal(std::filesystem::path path, std::unique_ptr<sqlite3, Closer> db)
    : path_(std::move(path)), db_(std::move(db)) {}
Journal::Journal(Journal&&) noexcept = default;
Journal& Journal::operator=(Journal&&) noexcept = default;
Journal::~Journal() = default;

LatencyHistogram::Snapshot Journal::commit_latency() const {
    return commit_latency_histogram().snapshot();
}

Result<Journal> Journal::open(const std::filesystem::path& path) {
    return guard([&]() -> Journal {
        sqlite3* raw = nullptr;
        const int rc = sqlite3_open_v2(path.c_str(), &raw,
                                       SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
        std::unique_ptr<sqlite3, Closer> db(raw);
        if (rc != SQLITE_OK) {
            fail(Errc::io, prefix(path) + "cannot open: " +
                               (raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
        }
        sqlite3_extended_result_codes(db.get(), 1);
        sqlite3_busy_timeout(db.get(), 5000);
        // SQLite falls back to reading a file it cannot write (read-only, immutable, on a
        // read-only mount); a journal that cannot record must stop the daemon at start, not
        // fault its sessions later.
        const int access_error = ::access(path.c_str(), W_OK) != 0 ? errno : 0;
        if (sqlite3_db_readonly(db.get(), "main") == 1 || access_error != 0) {
            fail(Errc::io, prefix(path) + "is read-only (" +
                               (access_error != 0 ? std::strerror(access_error)
                                                  : "SQLite could open it only for reading") +
                               "): the journal must be writable");
        }
        const auto folder = path.has_parent_path() ? path.parent_path() : ".";
        if (::access(folder.c_str(), W_OK) != 0) {
            fail(Errc::io, prefix(path) + "its folder " + folder.string() + " is not writable (" +
                               std::strerror(errno) +
                               "): SQLite keeps its -wal and -shm files there");
        }

        // Reading the version is the first access to the file: a file that is not a database
        // fails here, before anything is written to it.
        const int version = user_version(db.get(), path);
        if (version > kSchemaVersion) {
            fail(Errc::not_supported, prefix(path) + "schema version " + std::to_string(version) +
                                          " is newer than this program's (" +
                                          std::to_string(kSchemaVersion) +
                                          "); use a newer gyrocal");
        }
        {
            Statement s(db.get(), path, "PRAGMA journal_mode = WAL");
            s.step();
            if (s.column_text(0) != "wal") {
                fail(Errc::io, prefix(path) + "cannot use WAL mode (journal_mode is '" +
                                   s.column_text(0) + "')");
            }
        }
        exec(db.get(), path, "PRAGMA synchronous = FULL");
        exec(db.get(), path, "PRAGMA foreign_keys = ON");
        if (version < kSchemaVersion) {
            create_or_migrate(db.get(), path);
        }
        // Issue 30 item 10: the procedure's files, each as the compile read it. Beside the
        // chain, not in it: their texts concatenate to the chained procedure_snapshot, which
        // the daemon checks before it compiles from them, so an edit of this table is refused
        // as an edit of the snapshot would be named by verify.
        exec(db.get(), path, kProcedureFilesTable);
        ensure_identity(db.get(), path);
        const JournalFileId id = file_id(path);
        Journal journal(path, std::move(db));
        journal.file_ = id;
        return journal;
    });
}

Result<Journal> Journal::open_read_only(const std::filesystem::path& path) {
    return guard([&]() -> Journal {
        sqlite3* raw = nullptr;
        const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
        std::unique_ptr<sqlite3, Closer> db(raw);
        if (rc != SQLITE_OK) {
            fail(Errc::io, prefix(path) + "cannot open for reading: " +
                               (raw != nullptr ? sqlite3_errmsg(raw) : sqlite3_errstr(rc)));
        }
        sqlite3_extended_result_codes(db.get(), 1);
        sqlite3_busy_timeout(db.get(), 5000);
        const int version = user_version(db.get(), path);
        if (version != kSchemaVersion) {
            fail(Errc::not_supported,
                 prefix(path) + "schema version " + std::to_string(version) +
                     (version > kSchemaVersion
                          ? " is newer than this program's (" + std::to_string(kSchemaVersion) +
                                "); use a newer gyrocal"
                          : " is older than this program's (" + std::to_string(kSchemaVersion) +
                                "); it is migrated (and chained) when gyrocald opens it"));
        }
        const JournalFileId id = file_id(path);
        Journal journal(path, std::move(db));
        journal.file_ = id;
        return journal;
    });
}

Result<void> Journal::check_file() const {
    return guard([&] { check_same_file(path_, file_); });
}

Result<void> Journal::create_session(const SessionRecord& r) {
    return guard([&] {
        if (r.id.empty()) {
            fail(Errc::invalid_state, prefix(path_) + "a session needs an id");
        }
        Transaction tx(db_.get(), path_, &file_);
        if (session_state(db_.get(), path_, r.id)) {
            fail(Errc::invalid_state, prefix(path_) + "session '" + r.id + "' already exists");
        }
        const std::string now = utc_now();
        Statement s(db_.get(), path_,
                    std::string{"INSERT INTO sessions ("} + kSessionColumns +
                        ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                        "?, ?)");
        s.text(1, r.id)
            .text(2, to_string(r.state))
            .text(3, r.station_file)
            .text(4, r.station_sha256)
            .text(5, r.station_snapshot)
            .text(6, r.procedure_file)
            .text(7, r.procedure_sha256)
            .text(8, r.procedure_snapshot)
            .text(9, r.instrument_model)
            .text(10, r.instrument_serial)
            .text(11, r.operator_name)
            .integer(12, r.unattended ? 1 : 0)
            .text(13, r.created_at.empty() ? now : r.created_at)
            .text(14, r.updated_at.empty() ? now : r.updated_at)
            .text(15, r.state_reason)
            .opt_text(16, r.broken_reason.empty()
                              ? std::nullopt
                              : std::optional<std::string_view>{r.broken_reason})
            .text(17, r.instrument_manufacturer)
            .text(18, r.customer_name)
            .text(19, r.customer_address)
            .text(20, r.laboratory_file)
            .text(21, r.laboratory_snapshot)
            .text(22, r.overrides)
            .text(23, r.language);
        s.run();
        for (std::size_t i = 0; i < r.procedure_files.size(); ++i) {
            const ProcedureFile& f = r.procedure_files[i];
            Statement p(db_.get(), path_,
                        "INSERT INTO procedure_files (session_id, ord, name, sha256, text) "
                        "VALUES (?, ?, ?, ?, ?)");
            p.text(1, r.id)
                .integer(2, static_cast<std::int64_t>(i))
                .text(3, f.name)
                .text(4, f.sha256)
                .text(5, f.text);
            p.run();
        }
        start_chain(db_.get(), path_, r.id);
        tx.commit();
    });
}

Result<void> Journal::set_state(std::string_view id, SessionState state, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        update_state(db_.get(), path_, id, state, reason);
        tx.commit();
    });
}

Result<void> Journal::mark_broken(std::string_view id, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        update_state(db_.get(), path_, id, SessionState::broken, reason);
        insert_event(db_.get(), path_, id, EventKind::broken, reason, std::nullopt);
        tx.commit();
    });
}

Result<void> Journal::mark_reanalysed(std::string_view id, std::string_view reason) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto current = session_state(db_.get(), path_, id);
        if (!current || (*current != SessionState::broken && *current != SessionState::finished)) {
            fail(Errc::invalid_state,
                 prefix(path_) + "session '" + std::string{id} + "' is " +
                     (current ? std::string{to_string(*current)} : std::string{"not there"}) +
                     ": only a broken or finished session is reanalysed");
        }
        // The one way out of broken (issue 30 item 4): its results made from the record. The
        // broken reason stays, the reanalyse event says what made it finished.
        Statement s(db_.get(), path_,
                    "UPDATE sessions SET state = 'finished', state_reason = ?, updated_at = ? "
                    "WHERE id = ?");
        s.text(1, "reanalysed").text(2, utc_now()).text(3, id);
        s.run();
        insert_event(db_.get(), path_, id, EventKind::reanalyse, reason, std::nullopt);
        tx.commit();
    });
}

Result<Event> Journal::append_event(std::string_view session_id, EventKind kind,
                                    std::string_view reason, std::optional<double> station_time_s) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Event e = insert_event(db_.get(), path_, session_id, kind, reason, station_time_s);
        tx.commit();
        return e;
    });
}

Result<void> Journal::begin_run(std::string_view session_id, std::string_view run_key,
                                std::int64_t run_index) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        if (const auto state = run_state(db_.get(), path_, session_id, run_key)) {
            fail(Errc::invalid_state, prefix(path_) + describe_run(session_id, run_key) +
                                          " is already " + std::string{to_string(*state)});
        }
        Statement s(db_.get(), path_,
                    "INSERT INTO runs (session_id, run_key, run_index, state, started_at) "
                    "VALUES (?, ?, ?, 'started', ?)");
        s.text(1, session_id).text(2, run_key).integer(3, run_index).text(4, utc_now());
        s.run();
        tx.commit();
    });
}

Result<void> Journal::commit_reading(std::string_view session_id, const JournalReading& r) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, r.run_key);
        if (!state) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, r.run_key) + " was not begun");
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, r.run_key) + " is already committed");
        }
        {
            Statement s(db_.get(), path_,
                        "SELECT run_key FROM readings WHERE session_id = ? AND reading_index = ?");
            s.text(1, session_id).integer(2, r.reading_index);
            if (s.step()) {
                fail(Errc::invalid_state, prefix(path_) + "session '" + std::string{session_id} +
                                              "' already holds reading " +
                                              std::to_string(r.reading_index) + " (run '" +
                                              s.column_text(0) + "')");
            }
        }
        const auto& x = r.reading;
        Statement s(db_.get(), path_,
                    "INSERT INTO readings (session_id, run_key, reading_index, trigger_id, "
                    "station_time_s, host_time, item, repeat, rate_deg_s, pointing, point_deg, "
                    "t_s, table_deg, gyro_counts, gyro_deg, temperature_c, humidity_pct, flags) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        std::string flags;
        for (const auto& f : x.flags) {
            flags += (flags.empty() ? "" : ";") + f;
        }
        s.text(1, session_id)
            .text(2, r.run_key)
            .integer(3, r.reading_index)
            .integer(4, static_cast<std::int64_t>(r.trigger_id))
            .opt_real(5, r.station_time_s)
            .text(6, r.host_time.empty() ? utc_now() : r.host_time)
            .text(7, analysis::to_string(x.item))
            .opt_integer(8, x.repeat ? std::optional<std::int64_t>{*x.repeat} : std::nullopt)
            .opt_real(9, x.rate_deg_s)
            .opt_text(10, x.pointing ? std::optional<std::string_view>{to_string(*x.pointing)}
                                     : std::nullopt)
            .opt_real(11, x.point_deg)
            .opt_real(12, x.t_s)
            .opt_real(13, x.table_deg)
            .opt_real(14, x.gyro_counts)
            .opt_real(15, x.gyro_deg)
            .opt_real(16, r.temperature_c)
            .opt_real(17, r.humidity_pct)
            .text(18, flags);
        s.run();
        link_row(db_.get(), path_, kReadings, sqlite3_last_insert_rowid(db_.get()), session_id);
        tx.commit();  // synchronous=FULL: the WAL is synced before COMMIT returns
    });
}

Result<void> Journal::commit_run(std::string_view session_id, std::string_view run_key,
                                 std::optional<double> end_station_time_s,
                                 std::span<const analysis::Flag> flags,
                                 std::span<const RunDeviceStats> device_stats) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, run_key);
        if (!state) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, run_key) + " was not begun");
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, run_key) + " is already committed");
        }
        Statement s(db_.get(), path_,
                    "UPDATE runs SET state = 'committed', committed_at = ?, end_station_time_s = ? "
                    "WHERE session_id = ? AND run_key = ?");
        s.text(1, utc_now()).opt_real(2, end_station_time_s).text(3, session_id).text(4, run_key);
        s.run();
        {
            Statement r(db_.get(), path_,
                        "SELECT rowid FROM runs WHERE session_id = ? AND run_key = ?");
            r.text(1, session_id).text(2, run_key);
            r.step();
            link_row(db_.get(), path_, kRuns, r.column_integer(0), session_id);
        }
        for (const auto& f : flags) {
            insert_flag(db_.get(), path_, session_id, run_key, f);
        }
        for (const auto& d : device_stats) {
            insert_device_stats(db_.get(), path_, session_id, run_key, d);
        }
        tx.commit();
    });
}

Result<std::size_t> Journal::discard_uncommitted_run(std::string_view session_id,
                                                     std::string_view run_key,
                                                     std::string_view reason) {
    return guard([&]() -> std::size_t {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, run_key);
        if (!state) {
            return 0;
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state, prefix(path_) + describe_run(session_id, run_key) +
                                          " is committed; its readings are kept");
        }
        std::size_t deleted = 0;
        {
            // Issue 30 item 1: each linked reading keeps its place as a tombstone, itself a
            // link whose hash covers the reading and why it went.
            std::vector<std::int64_t> linked;
            Statement s(db_.get(), path_,
                        "SELECT id FROM readings WHERE session_id = ? AND run_key = ? AND "
                        "chain_seq IS NOT NULL ORDER BY chain_seq");
            s.text(1, session_id).text(2, run_key);
            while (s.step()) {
                linked.push_back(s.column_integer(0));
            }
            const std::string why =
                reason.empty() ? describe_run(session_id, run_key) +
                                     " was interrupted before its commit; it is redone whole"
                               : std::string{reason};
            for (const auto id : linked) {
                tombstone_row(db_.get(), path_, kReadings, id, session_id, why);
            }
        }
        {
            Statement s(db_.get(), path_,
                        "DELETE FROM readings WHERE session_id = ? AND run_key = ?");
            s.text(1, session_id).text(2, run_key);
            s.run();
            deleted = static_cast<std::size_t>(sqlite3_changes64(db_.get()));
        }
        Statement s(db_.get(), path_, "DELETE FROM runs WHERE session_id = ? AND run_key = ?");
        s.text(1, session_id).text(2, run_key);
        s.run();
        tx.commit();
        return deleted;
    });
}

Result<void> Journal::append_flag(std::string_view session_id, const analysis::Flag& flag) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        insert_flag(db_.get(), path_, session_id, std::nullopt, flag);
        tx.commit();
    });
}

Result<void> Journal::store_results(std::string_view session_id, std::string_view results_json) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Statement s(db_.get(), path_,
                    "INSERT OR REPLACE INTO results (session_id, results_json) VALUES (?, ?)");
        s.text(1, session_id).text(2, results_json);
        s.run();
        tx.commit();
    });
}

Result<void> Journal::store_certificate(std::string_view session_id,
                                        const std::vector<std::uint8_t>& pdf,
                                        std::string_view xml) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        require_session(db_.get(), path_, session_id);
        Statement s(db_.get(), path_,
                    "INSERT OR REPLACE INTO certificates (session_id, pdf, xml) VALUES (?, ?, ?)");
        s.text(1, session_id).blob(2, pdf).text(3, xml);
        s.run();
        tx.commit();
    });
}

Result<IssuedCertificate> Journal::store_issued(const IssuedCertificate& c) {
    return guard([&] {
        const auto refuse = [&](const std::string& why) {
            fail(Errc::invalid_state,
                 prefix(path_) + "certificate " +
                     (c.number.empty() ? std::string{"(no number)"} : "'" + c.number + "'") +
                     " of session '" + c.session_id + "': " + why);
        };
        if (c.serial < 1) {
            refuse("serial " + std::to_string(c.serial) + " is not 1 or more");
        }
        if (c.number.empty()) {
            refuse("a certificate needs a number");
        }
        if (c.correction != "" && c.correction != "amendment" && c.correction != "substitution") {
            refuse("correction '" + c.correction + "' is none of amendment, substitution");
        }
        if (c.replaces.empty() != c.correction.empty()) {
            refuse(c.replaces.empty()
                       ? "a " + c.correction + " must name the certificate it replaces"
                       : "replacing '" + c.replaces +
                             "' needs a correction (amendment or substitution)");
        }
        if (!c.correction.empty() && c.reason.empty()) {
            refuse("a correction needs a reason");
        }
        Transaction tx(db_.get(), path_, &file_);
        const auto state = session_state(db_.get(), path_, c.session_id);
        if (!state) {
            fail(Errc::invalid_state, prefix(path_) + "no session '" + c.session_id + "'");
        }
        if (*state != SessionState::finished) {
            refuse("the session is " + std::string{to_string(*state)} +
                   "; only a finished session's certificate is issued");
        }
        {
            Statement s(db_.get(), path_,
                        "SELECT serial, number FROM issued_certificates WHERE serial = ? OR "
                        "number = ?");
            s.integer(1, c.serial).text(2, c.number);
            if (s.step()) {
                refuse(s.column_integer(0) == c.serial
                           ? "serial " + std::to_string(c.serial) + " is taken (by '" +
                                 s.column_text(1) + "')"
                           : "the number is taken (by serial " +
                                 std::to_string(s.column_integer(0)) + ")");
            }
        }
        if (!c.replaces.empty()) {
            Statement s(db_.get(), path_,
                        "SELECT session_id FROM issued_certificates WHERE number = ?");
            s.text(1, c.replaces);
            if (!s.step() || s.column_text(0) != c.session_id) {
                refuse("it replaces '" + c.replaces +
                       "', which is no certificate issued for this session");
            }
            Statement t(db_.get(), path_,
                        "SELECT number FROM issued_certificates WHERE replaces = ?");
            t.text(1, c.replaces);
            if (t.step()) {
                refuse("'" + c.replaces + "' is already replaced by '" + t.column_text(0) + "'");
            }
        }
        IssuedCertificate stored = c;
        if (stored.issued_at.empty()) {
            stored.issued_at = utc_now();
        }
        {
            Statement s(db_.get(), path_,
                        std::string{"INSERT INTO issued_certificates ("} + kIssuedColumns +
                            ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
            s.integer(1, stored.serial)
                .text(2, stored.number)
                .text(3, stored.session_id)
                .text(4, stored.signatory)
                .text(5, stored.signatory_function)
                .text(6, stored.issued_by)
                .text(7, stored.issued_at)
                .text(8, stored.replaces)
                .text(9, stored.correction)
                .text(10, stored.reason)
                .blob(11, stored.pdf)
                .text(12, stored.xml);
            s.run();
        }
        link_row(db_.get(), path_, kIssued, stored.serial, stored.session_id);
        const std::string reason =
            stored.correction.empty()
                ? "certificate " + stored.number + " issued by " + stored.issued_by
                : "certificate " + stored.number + " (" + stored.correction + " of " +
                      stored.replaces + ") issued by " + stored.issued_by + ": " + stored.reason;
        insert_event(db_.get(), path_, stored.session_id, EventKind::issue, reason, std::nullopt);
        tx.commit();
        return stored;
    });
}

Result<ChainReport> Journal::verify(std::string_view session_id,
                                    const std::optional<PublicKey>& trusted) const {
    return guard([&] { return verify_chain(db_.get(), path_, session_id, trusted); });
}

}  // namespace gyrocal::journal
