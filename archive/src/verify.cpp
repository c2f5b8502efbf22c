// `gyrocal-archive --verify` (verify.hpp): PostgreSQL's copy put back into a scratch journal and
// walked by the journal's own verifier.

#include "gyrocal/archive/verify.hpp"

#include <sqlite3.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "journal_source.hpp"
#include "tables.hpp"

namespace gyrocal::archive {

namespace {

namespace fs = std::filesystem;
using detail::kTables;

// PostgreSQL's type oids (pg_type.dat) of the archive's columns.
constexpr pqxx::oid kInt8 = 20;
constexpr pqxx::oid kInt2 = 21;
constexpr pqxx::oid kInt4 = 23;
constexpr pqxx::oid kFloat8 = 701;
constexpr pqxx::oid kBytea = 17;

// A temporary folder, removed with what is in it.
class ScratchDir {
  public:
    ScratchDir() {
        std::string templ = (fs::temp_directory_path() / "gyrocal-archive-verify-XXXXXX").string();
        if (::mkdtemp(templ.data()) == nullptr) {
            throw std::runtime_error("cannot make a scratch folder in " +
                                     fs::temp_directory_path().string());
        }
        path_ = templ;
    }
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const fs::path& path() const { return path_; }

  private:
    fs::path path_;
};

// Binds PostgreSQL's value as the journal stored it: bigint as INTEGER, double precision as
// REAL, bytea as BLOB, text as TEXT, NULL as NULL. The journal's column affinities then store
// each exactly as the journal did (an integral REAL in an INTEGER column becomes INTEGER again).
void bind(sqlite3_stmt* s, int i, const pqxx::field& f) {
    if (f.is_null()) {
        sqlite3_bind_null(s, i);
        return;
    }
    switch (f.type()) {
        case kInt8:
        case kInt4:
        case kInt2:
            sqlite3_bind_int64(s, i, std::strtoll(f.c_str(), nullptr, 10));
            break;
        case kFloat8:
            // extra_float_digits = 3: the shortest text that reads back the same double.
            sqlite3_bind_double(s, i, std::strtod(f.c_str(), nullptr));
            break;
        case kBytea: {
            const pqxx::binarystring b(f);
            sqlite3_bind_blob(s, i, b.data(), static_cast<int>(b.size()), SQLITE_TRANSIENT);
            break;
        }
        default:
            sqlite3_bind_text(s, i, f.c_str(), static_cast<int>(f.size()), SQLITE_TRANSIENT);
    }
}

// Puts the copy of one journal back; "" or what could not be put back.
std::string rebuild(pqxx::read_transaction& r, const fs::path& path, const std::string& station,
                    const std::string& journal) {
    {
        auto made = journal::Journal::open(path);  // the journal's own schema, current version
        if (!made) {
            return made.error().describe();
        }
    }
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE, nullptr);
    std::unique_ptr<sqlite3, detail::SqliteCloser> db(raw);
    if (rc != SQLITE_OK) {
        return "cannot open the scratch journal " + path.string();
    }
    sqlite3_exec(db.get(), "BEGIN", nullptr, nullptr, nullptr);
    for (const auto& t : kTables) {
        const std::string name{t.name};
        if (!detail::has_table(db.get(), name)) {
            continue;
        }
        const auto rows = r.exec_params("SELECT " + std::string{t.columns} + " FROM " + name +
                                            " WHERE station_id = $1 AND journal_id = $2",
                                        station, journal);
        std::string placeholders;
        for (pqxx::row::size_type c = 0; c < rows.columns(); ++c) {
            placeholders += c == 0 ? "?" : ", ?";
        }
        const std::string sql = "INSERT INTO " + name + " (" + std::string{t.columns} +
                                ") VALUES (" + placeholders + ")";
        sqlite3_stmt* st = nullptr;
        if (sqlite3_prepare_v2(db.get(), sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
            return name + ": " + sqlite3_errmsg(db.get());
        }
        const std::unique_ptr<sqlite3_stmt, detail::StatementCloser> stmt(st);
        for (const auto& row : rows) {
            sqlite3_reset(st);
            for (pqxx::row::size_type c = 0; c < row.size(); ++c) {
                bind(st, static_cast<int>(c) + 1, row[c]);
            }
            if (sqlite3_step(st) != SQLITE_DONE) {
                // A copy altered past what the journal's own constraints allow.
                return name + " row " + row[0].c_str() +
                       " is no journal's row: " + sqlite3_errmsg(db.get());
            }
        }
    }
    if (sqlite3_exec(db.get(), "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
        return std::string{"cannot commit the scratch journal: "} + sqlite3_errmsg(db.get());
    }
    return {};
}

}  // namespace

VerifyOutcome verify_archive(pqxx::connection& pg, std::ostream& out,
                             const std::optional<std::string>& station) {
    VerifyOutcome outcome;
    pqxx::read_transaction r(pg);
    r.exec0("SET LOCAL extra_float_digits = 3");
    r.exec0("SET LOCAL bytea_output = 'hex'");
    const auto journals =
        station ? r.exec_params(
                      "SELECT station_id, journal_id FROM journals WHERE station_id = $1 "
                      "ORDER BY station_id, journal_id",
                      *station)
                : r.exec(
                      "SELECT station_id, journal_id FROM journals ORDER BY station_id, "
                      "journal_id");
    for (const auto& j : journals) {
        const std::string sid = j[0].c_str();
        const std::string jid = j[1].c_str();
        const std::string name = "station " + sid + " journal " + jid + ": ";
        const auto sessions = r.exec_params(
            "SELECT id FROM sessions WHERE station_id = $1 AND journal_id = $2 ORDER BY "
            "created_at, id",
            sid, jid);
        const ScratchDir scratch;
        const fs::path path = scratch.path() / "journal.sqlite";
        if (const std::string why = rebuild(r, path, sid, jid); !why.empty()) {
            out << name << why << "\n";
            outcome.sessions += static_cast<std::int64_t>(sessions.size());
            outcome.broken += static_cast<std::int64_t>(sessions.size());
            continue;
        }
        auto copy = journal::Journal::open_read_only(path);
        if (!copy) {
            out << name << copy.error().describe() << "\n";
            ++outcome.broken;
            continue;
        }
        for (const auto& s : sessions) {
            ++outcome.sessions;
            const auto report = copy.value().verify(s[0].c_str());
            if (!report) {
                out << name << report.error().describe() << "\n";
                ++outcome.broken;
                continue;
            }
            // A bad link's report names its table and row; the session is named here.
            out << name
                << (report.value().ok() ? "" : "session " + std::string{s[0].c_str()} + ": ")
                << report.value().describe() << "\n";
            if (!report.value().ok()) {
                ++outcome.broken;
            }
        }
    }
    return outcome;
}

}  // namespace gyrocal::archive
