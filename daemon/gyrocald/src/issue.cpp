#include "issue.hpp"

#include "gyrocal/session/record_outputs.hpp"
#include "gyrocal/session/session.hpp"
#include "recorded_procedure.hpp"

namespace gyrocal::daemon {

using control::ErrorCode;

std::variant<IssueJob, IssueRefusal> plan_issue(
    const journal::Journal& journal, const control::IssueRequest& r,
    const std::optional<station::Laboratory>& daemon_lab, const std::string& today) {
    const auto refuse = [](ErrorCode code, std::string message) {
        return IssueRefusal{code, std::move(message)};
    };
    auto rec = journal.session(r.session);
    if (!rec) {
        return refuse(ErrorCode::not_found, "no session '" + r.session + "'");
    }
    IssueJob job;
    job.record = std::move(rec).value();
    if (job.record.state != journal::SessionState::finished) {
        return refuse(ErrorCode::invalid_state,
                      "session " + r.session + " is " +
                          std::string{journal::to_string(job.record.state)} +
                          ": only a finished session's certificate is issued");
    }
    std::optional<station::Laboratory> lab;
    try {
        lab = session::laboratory_of(job.record);
    } catch (const InputError& e) {
        return refuse(ErrorCode::internal,
                      "the laboratory the session snapshotted does not parse: " + e.summary());
    }
    if (!lab && daemon_lab) {
        // Started before the daemon had a laboratory: the one it has now issues it, and the
        // certificate names it.
        lab = daemon_lab;
        job.record.laboratory_file = daemon_lab->file;
        job.record.laboratory_snapshot = daemon_lab->text;
    }
    if (!lab) {
        return refuse(ErrorCode::invalid_state,
                      "no laboratory: the certificate's issuer and signatories come from the "
                      "laboratory file (gyrocald.yaml `laboratory:`)");
    }
    const auto signatory = lab->signatory(r.signatory);
    if (!signatory) {
        std::string names;
        for (const auto& s : lab->signatories) {
            names += (names.empty() ? "" : ", ") + s.name;
        }
        return refuse(ErrorCode::forbidden,
                      "'" + r.signatory + "' is not a signatory of " + lab->identity.name +
                          " (signatories: " + (names.empty() ? "none" : names) + ")");
    }
    auto current = journal.current_issued(r.session);
    if (!current) {
        return refuse(ErrorCode::internal, current.error().describe());
    }
    if (current.value() && !r.replaces) {
        const auto& c = *current.value();
        return refuse(ErrorCode::invalid_state,
                      "session " + r.session + "'s certificate is issued already, as " + c.number +
                          " (" + c.issued_at.substr(0, 10) + ", " + c.signatory +
                          "); a correction is a new certificate: name it with replaces " +
                          c.number + ", correction amendment|substitution and a reason");
    }
    if (r.replaces && (!current.value() || current.value()->number != *r.replaces)) {
        return refuse(
            ErrorCode::invalid_state,
            "'" + *r.replaces + "' is not session " + r.session + "'s current certificate (" +
                (current.value() ? current.value()->number : std::string{"none issued"}) + ")");
    }
    auto readings = journal.readings(r.session);
    auto flags = journal.flags(r.session);
    auto runs = journal.committed_runs(r.session);
    auto serial = journal.next_certificate_serial();
    if (!readings || !flags || !runs || !serial) {
        return refuse(ErrorCode::internal, "journal: cannot read the session's records");
    }
    auto files = journal.procedure_files(r.session);
    if (!files) {
        return refuse(ErrorCode::internal, files.error().describe());
    }
    job.procedure_files = std::move(files).value();
    job.readings = std::move(readings).value();
    if (auto chunks = journal.static_chunks(r.session)) {
        job.static_chunks = std::move(chunks).value();
    } else {
        return refuse(ErrorCode::internal, chunks.error().describe());
    }
    job.flags = std::move(flags).value();
    for (const auto& run : runs.value()) {
        job.station_time_s = std::max(job.station_time_s, run.end_station_time_s.value_or(0.0));
    }
    const int year = std::stoi(today.substr(0, 4));
    auto& c = job.issued;
    c.serial = serial.value();
    c.number = lab->certificate_number(c.serial, year);
    c.session_id = r.session;
    c.signatory = signatory->name;
    c.signatory_function = signatory->function;
    c.issued_by = r.operator_name;
    c.replaces = r.replaces.value_or("");
    c.correction = r.correction.value_or("");
    c.reason = r.reason.value_or("");
    job.status.issued = true;
    job.status.number = c.number;
    job.status.issue_date = today;
    job.status.signatory = *signatory;
    job.status.replaces = c.replaces;
    job.status.correction = c.correction;
    job.status.correction_reason = c.reason;
    return job;
}

Result<session::Outputs> render_issued(const IssueJob& job) {
    const journal::SessionRecord& r = job.record;
    try {
        const station::Station st = session::snapshot_station(r, nullptr);
        auto plan = compile_recorded(r, job.procedure_files, st.limits);
        if (!plan) {
            return plan.error();
        }
        session::RecordContext in;
        in.record = &r;
        in.plan = &plan.value();
        in.station = &st;
        in.readings = job.readings;
        in.static_chunks = job.static_chunks;
        in.flags = job.flags;
        in.status = job.status;
        in.virtual_clock = st.simulated;
        in.station_time_s = job.station_time_s;
        return session::outputs_from_record(in);
    } catch (const InputError& e) {
        return make_error(Errc::invalid_state, e.summary());
    }
}

}  // namespace gyrocal::daemon
