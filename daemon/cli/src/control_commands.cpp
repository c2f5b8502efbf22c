// `gyrocal start`, `status`, and the control verbs pause, resume, abort, confirm and reanalyse.

#include <cstdio>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/control/text.hpp"
#include "gyrocal/session/device_stats.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

std::string percent_text(const Json& percent) {
    if (!percent.is_number()) {
        return "-";
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.1f%%", percent.get<double>());
    return buffer;
}

const Json& field(const Json& object, const char* name) {
    static const Json kNull;
    if (!object.is_object()) {
        return kNull;
    }
    const auto it = object.find(name);
    return it == object.end() ? kNull : *it;
}

}  // namespace

void print_status(std::ostream& out, const Json& status) {
    const std::string id = text_of(field(status, "id"));
    out << "session    " << id << " (station " << text_of(field(status, "station"))
        << ", procedure " << text_of(field(status, "procedure")) << ")\n";
    const Json& instrument = field(status, "instrument");
    out << "operator   " << text_of(field(status, "operator")) << ", instrument "
        << text_of(field(instrument, "model")) << " " << text_of(field(instrument, "serial"))
        << (field(status, "unattended") == true ? ", unattended" : "") << "\n";
    out << "state      " << text_of(field(status, "state"));
    if (const Json& reason = field(status, "reason"); reason.is_string() && !reason.empty()) {
        out << " (" << text_of(reason) << ")";
    }
    if (field(status, "pause_requested") == true) {
        out << ", pause requested at the next run boundary";
    }
    out << "\n";
    out << "step       " << text_of(field(status, "step")) << "\n";
    const Json& run = field(status, "run");
    out << "run        " << run_of(field(run, "index"), field(run, "count"));
    if (const Json& key = field(run, "key"); key.is_string()) {
        out << "  " << text_of(key);
    }
    out << "\n";
    out << "progress   " << percent_text(field(status, "progress_pct")) << "  ETA "
        << format_hms(field(status, "eta_s")) << "  elapsed "
        << format_hms(field(status, "elapsed_s")) << "\n";
    const Json& readings = field(status, "readings");
    out << "readings   " << text_of(field(readings, "committed")) << "/"
        << text_of(field(readings, "total")) << " committed\n";
    const Json& suspenders = field(status, "suspenders");
    if (suspenders.is_array() && !suspenders.empty()) {
        bool first = true;
        for (const auto& s : suspenders) {
            out << (first ? "suspended  " : "           ") << text_of(field(s, "condition")) << ": "
                << text_of(field(s, "reason")) << " (since " << format_hms(field(s, "since_s"))
                << ")\n";
            first = false;
        }
    } else {
        out << "suspended  no\n";
    }
    // Each device's state and what it did since the daemon made it (docs/operating.md "Talking to
    // the daemon"): the first place to look when a run faults at 3 a.m.
    const Json& devices = field(status, "devices");
    if (devices.is_array()) {
        bool first = true;
        for (const auto& d : devices) {
            out << (first ? "devices    " : "           ") << text_of(field(d, "role")) << " "
                << text_of(field(d, "device")) << " (" << text_of(field(d, "state"))
                << "): " << control::printable(session::stats_line(d)) << "\n";
            first = false;
        }
    }
    const Json& prompt = field(status, "prompt");
    if (prompt.is_object()) {
        const std::string prompt_id = text_of(field(prompt, "id"));
        out << "prompt     " << prompt_id << ": " << text_of(field(prompt, "text")) << "\n"
            << "           confirm with: gyrocal confirm " << id << " --prompt " << prompt_id
            << "\n";
    }
}

int start_command(const StartArgs& a, const ClientOptions& options, std::ostream& out,
                  std::ostream& err) {
    const control::StartRequest& start = a.request;
    Json body;
    if (const int code = call(options, start, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    // The id alone on the first line: `id=$(gyrocal start ...)`.
    const std::string id = text_of(field(body, "session"));
    out << id << "\n";
    err << "session " << id << " " << text_of(field(body, "state")) << " on station "
        << start.station << ": " << text_of(field(body, "runs")) << " runs, "
        << text_of(field(body, "readings")) << " readings, estimated "
        << format_hms(field(body, "estimate_s")) << " of station time\n"
        << "follow it with: gyrocal watch " << id << "\n";
    if (const Json& warnings = field(body, "warnings"); warnings.is_array()) {
        for (const auto& w : warnings) {
            err << "warning: " << text_of(w) << "\n";
        }
    }
    return kExitOk;
}

// `gyrocal issue SESSION --signatory NAME`: the certificate issued, numbered and frozen; a
// correction names the number it replaces, how (amendment or substitution) and why.
int issue_command(const IssueArgs& a, const ClientOptions& options, std::ostream& out,
                  std::ostream& err) {
    control::IssueRequest issue;
    issue.session = a.session;
    issue.signatory = a.signatory;
    // Who asks is journalled with the issue; the signatory, unless someone else says so.
    issue.operator_name = a.operator_name.value_or(issue.signatory);
    issue.replaces = a.replaces;
    issue.correction = a.correction;
    issue.reason = a.reason;
    Json body;
    if (const int code = call(options, issue, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    // The number alone on the first line: `number=$(gyrocal issue ...)`.
    out << text_of(field(body, "number")) << "\n";
    err << "session " << issue.session << ": certificate " << text_of(field(body, "number"))
        << " issued by " << text_of(field(body, "signatory")) << " at "
        << text_of(field(body, "issued_at"));
    if (!text_of(field(body, "replaces")).empty() && text_of(field(body, "replaces")) != "-") {
        err << " (" << text_of(field(body, "correction")) << " of "
            << text_of(field(body, "replaces")) << ")";
    }
    err << "\n";
    return kExitOk;
}

int status_command(const StatusArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err) {
    control::StatusRequest status;
    status.session = a.session;
    Json body;
    if (const int code = call(options, status, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    if (status.session) {
        print_status(out, field(body, "session"));
        return kExitOk;
    }
    const Json& sessions = field(body, "sessions");
    if (!sessions.is_array() || sessions.empty()) {
        out << "no live sessions\n";
        return kExitOk;
    }
    bool first = true;
    for (const auto& s : sessions) {
        out << (first ? "" : "\n");
        print_status(out, s);
        first = false;
    }
    return kExitOk;
}

int control_command(const std::string& verb, const ControlArgs& a, const ClientOptions& options,
                    std::ostream& out, std::ostream& err) {
    const std::string& session = a.session;
    // The daemon acts only for the session's own operator (docs/operating.md "Talking to the
    // daemon").
    const std::string& operator_name = a.operator_name;
    control::Command command;
    if (verb == "pause") {
        command = control::PauseRequest{session, a.immediate, operator_name};
    } else if (verb == "resume") {
        command = control::ResumeRequest{session, operator_name};
    } else if (verb == "abort") {
        command = control::AbortRequest{session, operator_name};
    } else if (verb == "reanalyse") {
        command = control::ReanalyseRequest{session, operator_name};
    } else {
        command = control::ConfirmRequest{session, a.prompt, operator_name};
    }
    Json body;
    if (const int code = call(options, command, body, err); code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    // The reply comes as soon as the session has the request; its thread acts on it next.
    const std::string state = text_of(field(body, "state"));
    out << "session " << session << ": ";
    if (verb == "pause" && field(body, "deferred") == true) {
        out << "pause requested, taking effect at the next run boundary";
    } else if (verb == "pause") {
        out << "pause requested: the table stops now and the interrupted run is redone on "
               "resume";
    } else if (verb == "resume") {
        out << "resume requested: the session goes on at its first unfinished run";
    } else if (verb == "abort") {
        out << "abort requested: the table stops and the session ends aborted";
    } else if (verb == "reanalyse") {
        out << "reanalysed from the journal: " << field(body, "readings").dump()
            << " readings; results and draft certificate stored";
    } else {
        out << "confirmed: the session goes on";
    }
    out << " (state " << state << ")\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
