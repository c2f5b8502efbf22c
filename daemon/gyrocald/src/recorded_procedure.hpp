#pragma once
// A session's procedure as the journal recorded it (issue 30 item 10; ISO/IEC 17025 7.5, 7.11):
// the files the compile read at start, each with its text and SHA-256, and the plan compiled
// again from them alone, never from the procedures folder, for issue, amendment and reanalyse.
// A laboratory that improves or removes a procedure later still issues last week's sessions.

#include <filesystem>
#include <string>
#include <vector>

#include "gyrocal/api/result.hpp"
#include "gyrocal/engine/compiler.hpp"
#include "gyrocal/journal/journal.hpp"

namespace gyrocal::daemon {

// The files `compiled` read, named relative to the top file's folder (the top file first), as
// the journal stores them at start.
std::vector<journal::ProcedureFile> recorded_files(const engine::CompileResult& compiled,
                                                   const std::filesystem::path& top);

// The concatenated text of the plan's files as the compile read them (the procedure's SHA-256
// is taken over it): what the journal's procedure_snapshot holds.
std::string compiled_text(const engine::CompileResult& compiled);

// The session's plan compiled from `files` (Journal::procedure_files) against `limits`. Refused
// when a file's text is not its SHA-256's, or the texts compiled do not concatenate to the
// record's chained procedure_snapshot and procedure_sha256. A session started before the files
// were kept (`files` empty) compiles from the procedure folder as before, refused when the files
// there changed since.
Result<engine::Plan> compile_recorded(const journal::SessionRecord& record,
                                      const std::vector<journal::ProcedureFile>& files,
                                      const engine::StationLimits& limits);

}  // namespace gyrocal::daemon
