// The journal's identity and the procedure files of each session (identity.hpp).

#include "identity.hpp"

#include <array>
#include <cstdio>

#include "gyrocal/api/hex.hpp"
#include "gyrocal/journal/journal.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal {

namespace detail {

const char* const kProcedureFilesTable = R"sql(
CREATE TABLE IF NOT EXISTS procedure_files (
    session_id TEXT NOT NULL REFERENCES sessions (id),
    ord        INTEGER NOT NULL,
    name       TEXT NOT NULL,
    sha256     TEXT NOT NULL,
    text       TEXT NOT NULL,
    PRIMARY KEY (session_id, ord)
);
)sql";

namespace {

// A version 4 UUID from the kernel's random source.
std::string random_uuid(const std::filesystem::path& path) {
    std::array<unsigned char, 16> b{};
    std::FILE* f = std::fopen("/dev/urandom", "rb");
    const bool ok = f != nullptr && std::fread(b.data(), 1, b.size(), f) == b.size();
    if (f != nullptr) {
        std::fclose(f);
    }
    if (!ok) {
        fail(Errc::io, prefix(path) + "cannot read /dev/urandom for the journal's identity");
    }
    b[6] = static_cast<unsigned char>((b[6] & 0x0f) | 0x40);
    b[8] = static_cast<unsigned char>((b[8] & 0x3f) | 0x80);
    std::string out;
    for (std::size_t i = 0; i < b.size(); ++i) {
        if (i == 4 || i == 6 || i == 8 || i == 10) {
            out += '-';
        }
        out += hex_digit(b[i] >> 4U);
        out += hex_digit(b[i] & 0x0fU);
    }
    return out;
}

}  // namespace

// Issue 30 item 9: the identity, drawn once; a second writer racing here keeps the first's.
void ensure_identity(sqlite3* db, const std::filesystem::path& path) {
    exec(db, path,
         "CREATE TABLE IF NOT EXISTS journal_identity (one INTEGER PRIMARY KEY CHECK (one = 1), "
         "uuid TEXT NOT NULL, created_at TEXT NOT NULL)");
    Statement s(db, path,
                "INSERT OR IGNORE INTO journal_identity (one, uuid, created_at) VALUES (1, ?, ?)");
    s.text(1, random_uuid(path)).text(2, utc_now());
    s.run();
}

}  // namespace detail

using namespace detail;

Result<std::string> Journal::identity() const {
    return guard([&] {
        Statement t(db_.get(), path_,
                    "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = "
                    "'journal_identity'");
        if (!t.step()) {
            return std::string{};  // read-only, never opened by a daemon of issue 30
        }
        Statement s(db_.get(), path_, "SELECT uuid FROM journal_identity WHERE one = 1");
        return s.step() ? s.column_text(0) : std::string{};
    });
}

Result<std::vector<ProcedureFile>> Journal::procedure_files(std::string_view id) const {
    return guard([&] {
        std::vector<ProcedureFile> out;
        {
            // A journal opened read-only that no daemon of issue 30 has opened lacks it.
            Statement t(db_.get(), path_,
                        "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = "
                        "'procedure_files'");
            if (!t.step()) {
                return out;
            }
        }
        Statement s(db_.get(), path_,
                    "SELECT name, sha256, text FROM procedure_files WHERE session_id = ? "
                    "ORDER BY ord");
        s.text(1, id);
        while (s.step()) {
            out.push_back({s.column_text(0), s.column_text(1), s.column_text(2)});
        }
        return out;
    });
}

}  // namespace gyrocal::journal
