#pragma once
// The journal's identity (issue 30 item 9: a UUID drawn once, so a daemon can tell its journal
// from a new empty one) and the procedure files each session's start compiled (issue 30 item
// 10: every file, its hash and its text), private to the journal library.

#include <sqlite3.h>

#include <filesystem>

namespace gyrocal::journal::detail {

// The table of the procedure files, created at open.
extern const char* const kProcedureFilesTable;

// Creates the identity table and draws its UUID unless one is there.
void ensure_identity(sqlite3* db, const std::filesystem::path& path);

}  // namespace gyrocal::journal::detail
