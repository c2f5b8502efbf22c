#pragma once
// gyrocal-archive's configuration (issue 26 item 1; gyrocal-archive(8)): /etc/gyrocal/archive.yaml,
// read once at start into one value, every error at file:line:column with its key.
//
//   database: "service=gyrocal"         # a libpq connection string or URI, without a password
//   journals:
//     - { path: /var/lib/gyrocald/journal.sqlite, station: bay-2 }
//   poll_ms: 500                        # how often each journal is looked at (50..2000)
//
// The password is never in this file: libpq finds it in a service file (PGSERVICEFILE,
// ~/.pg_service.conf) or a password file (PGPASSFILE, ~/.pgpass). A `database` that names one
// (`password=` or a URI's user:password@) is refused.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace gyrocal::archive {

// One station's journal, as the archiver follows it.
struct JournalSource {
    std::filesystem::path path;  // the SQLite journal, opened for reading only
    std::string station;         // the station's identity: names every row copied from it
};

struct ArchiveConfig {
    std::string source;    // the file it was read from
    std::string database;  // libpq connection string or URI
    std::vector<JournalSource> journals;
    std::int64_t poll_ms = 500;  // lag ≤ 2 s needs a poll well under it
};

// Throws InputError with every problem found, each at file:line:column with its key.
ArchiveConfig load_archive_config(const std::filesystem::path& file);

// Whether a libpq connection string or URI carries a password (refused in the file).
bool names_password(const std::string& database);

}  // namespace gyrocal::archive
