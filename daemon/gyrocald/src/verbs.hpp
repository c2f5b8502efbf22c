#pragma once
// The control API's verbs that answer at once (docs/control-api.md "Control API"), as functions of
// what they read: the read verbs over the journal and the live sessions (read_verbs.cpp), and the
// commands to a live session, its operator's (control_verbs.cpp). Called by Server::dispatch on
// the event loop; the replies are whole lines (control/reply.hpp). `start` and `issue`, which
// answer later from the compile worker, are start_verb.cpp's and issue.cpp's.

#include <string>
#include <vector>

#include "gyrocal/control/request.hpp"
#include "gyrocal/daemon/session_registry.hpp"
#include "gyrocal/daemon/station_probe.hpp"
#include "gyrocal/journal/journal.hpp"

namespace gyrocal::daemon {

// ---- read verbs ----

// One session (live: its status; else what the journal knows), or every live one.
std::string status_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                        const control::Json& id, const control::StatusRequest& r);
// The stations with their probe's outcome and current session, and every journalled session;
// with a query (r.query()), one page of the sessions it matches and their `total`.
std::string list_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                      const std::vector<StationInfo>& stations, const control::Json& id,
                      const control::ListRequest& r);
// One session's record, events, overrides, certificates and devices.
std::string show_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                      const control::Json& id, const std::string& session);
// The results and the raw readings as CSV.
std::string results_verb(const journal::Journal& journal, const control::Json& id,
                         const control::ResultsRequest& request);
// The current issued certificate when there is one, else the draft (PDF, or DCC with xml).
std::string certificate_verb(const journal::Journal& journal, const control::Json& id,
                             const control::CertificateRequest& r);
// The session's hash chain recomputed: "intact", with the first bad row when it is not.
std::string verify_verb(const journal::Journal& journal, const control::Json& id,
                        const std::string& session);

// ---- control verbs: pause, resume, abort, confirm ----

// The live session `session` when `by` is its operator; else null, with the error reply in
// `reply` (its journalled state when it is not live, or not found, or forbidden).
session::Session* live_session(const journal::Journal& journal, const SessionRegistry& sessions,
                               const control::Json& id, const std::string& session,
                               const std::string& by, std::string& reply);
std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const control::Json& id, const control::PauseRequest& r);
std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const control::Json& id, const control::ResumeRequest& r);
std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const control::Json& id, const control::AbortRequest& r);
std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const control::Json& id, const control::ConfirmRequest& r);

}  // namespace gyrocal::daemon
