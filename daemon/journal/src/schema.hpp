#pragma once
// The journal's schema and its migrations (private to daemon/journal): version 1 as release 0.1
// wrote it, then each later version as the statements that turn the one before into it, so a
// journal of any earlier version opens (Journal::open) and is migrated in place.

#include <sqlite3.h>

#include <filesystem>

namespace gyrocal::journal::detail {

// Creates the schema on an empty file, or migrates an older one up to kSchemaVersion, in one
// write transaction (another process may have done it since the caller read the version).
void create_or_migrate(sqlite3* db, const std::filesystem::path& path);

}  // namespace gyrocal::journal::detail
