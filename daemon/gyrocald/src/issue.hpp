#pragma once
// Issuing a finished session's certificate (issue 12; ISO/IEC 17025 7.8.8): what the loop
// checks against the journal and the laboratory, and the drawing of the issued documents,
// which analyses the readings again and so runs on the compile worker.

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/control/request.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/session/outputs.hpp"
#include "gyrocal/station/laboratory.hpp"

namespace gyrocal::daemon {

struct IssueJob {
    journal::SessionRecord record;  // its laboratory snapshot: the one the certificate names
    std::vector<journal::ProcedureFile> procedure_files;  // what the plan is compiled from
    std::vector<journal::JournalReading> readings;
    std::vector<journal::StaticChunkRecord> static_chunks;  // issue 27
    std::vector<analysis::Flag> flags;
    double station_time_s = 0.0;
    journal::IssuedCertificate issued;  // serial, number, who, what it replaces
    report::CertificateStatus status;
};

// Why the request cannot be issued (code and message), checked on the loop.
struct IssueRefusal {
    control::ErrorCode code;
    std::string message;
};

// The checks and the job: the session finished, its laboratory (the record's snapshot, else
// the daemon's), the signatory listed there, a correction naming the current certificate and
// a first issue naming none; the next serial and its number, dated `today` (YYYY-MM-DD).
std::variant<IssueJob, IssueRefusal> plan_issue(
    const journal::Journal& journal, const control::IssueRequest& r,
    const std::optional<station::Laboratory>& daemon_lab, const std::string& today);

// On the compile worker: the plan compiled again from the journal's copy of the procedure
// files (compile_recorded, issue 30 item 10), the station from the record's snapshot, and the
// documents drawn as issued.
Result<session::Outputs> render_issued(const IssueJob& job);

}  // namespace gyrocal::daemon
