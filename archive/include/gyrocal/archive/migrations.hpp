#pragma once
// The archive's schema in versioned migrations (issue 26 item 1; docs/archive.md "Schema"):
// archive/migrations/NNN_name.sql, embedded in the program in their number's order and applied
// by `gyrocal-archive migrate`, every pending one in one transaction, each recorded in
// schema_migrations (version, name, applied_at). A migration once released is never edited: a
// change of the schema is a new file, and a table or column keeps its name (the registers of
// `gyrocal records` read them).

#include <pqxx/pqxx>
#include <span>
#include <string_view>
#include <vector>

namespace gyrocal::archive {

struct Migration {
    int version;  // 1, 2, 3… from the file name's number
    std::string_view name;
    std::string_view sql;
};

// Every embedded migration, by version.
std::span<const Migration> migrations();
// The latest embedded version: what this program's copier writes.
int latest_migration();

// Applies the embedded migrations not yet recorded, in one transaction (a concurrent migrate
// waits on the table's lock, then finds them applied); returns the versions applied now.
// Throws pqxx errors.
std::vector<int> migrate(pqxx::connection& db);

// The highest version recorded; 0 when schema_migrations does not exist.
int applied_version(pqxx::connection& db);

}  // namespace gyrocal::archive
