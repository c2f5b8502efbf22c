// The reanalyse verb (issue 30 item 4; docs/control-api.md "Control API", `reanalyse`): a session's results
// and draft certificate made again from its journal record alone, the procedure compiled from
// the journal's copy of its files (issue 30 item 10), never from the procedures folder. A
// session broken while its results were stored (a full disk) is finished by it once there is
// space. Checked on the loop, analysed on the compile worker, stored on the loop.

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <set>

#include "gyrocal/control/reply.hpp"
#include "gyrocal/daemon/server.hpp"
#include "gyrocal/session/record_outputs.hpp"
#include "gyrocal/session/session.hpp"
#include "recorded_procedure.hpp"

namespace gyrocal::daemon {

namespace asio = boost::asio;
using control::ErrorCode;
using control::Json;

namespace {

struct ReanalyseJob {
    journal::SessionRecord record;
    std::vector<journal::ProcedureFile> files;
    std::vector<journal::JournalReading> readings;
    std::vector<journal::StaticChunkRecord> static_chunks;  // issue 27
    std::vector<analysis::Flag> flags;
    std::set<std::string> committed;
    double station_time_s = 0.0;
    // Filled on the compile worker: the documents, or why not (code and message).
    std::optional<session::Outputs> outputs;
    ErrorCode code = ErrorCode::invalid_state;
    std::string why;
    std::size_t readings_used = 0;
};

// On the compile worker: the plan from the record, every one of its runs committed with all
// its readings (else refused, naming what is missing), then the documents as finish() makes
// them.
void analyse(ReanalyseJob& job) {
    const journal::SessionRecord& r = job.record;
    try {
        const station::Station st = session::snapshot_station(r, nullptr);
        auto plan = compile_recorded(r, job.files, st.limits);
        if (!plan) {
            job.why = plan.error().describe();
            return;
        }
        const engine::Plan& p = plan.value();
        std::vector<std::string> missing;
        std::set<std::string> keys;
        for (const auto& run : p.runs) {
            keys.insert(run.key);
            if (!job.committed.contains(run.key)) {
                missing.push_back(run.key);
            }
        }
        std::vector<journal::JournalReading> used;
        for (const auto& x : job.readings) {
            if (keys.contains(x.run_key) && job.committed.contains(x.run_key)) {
                used.push_back(x);
            }
        }
        if (!missing.empty() || used.size() != p.readings) {
            std::string names;
            for (std::size_t i = 0; i < missing.size() && i < 5; ++i) {
                names += (i ? ", " : "") + missing[i];
            }
            if (missing.size() > 5) {
                names += ", …";
            }
            job.why =
                "session " + r.id + "'s readings are incomplete: " + std::to_string(used.size()) +
                " of the procedure's " + std::to_string(p.readings) + " readings are committed" +
                (missing.empty() ? std::string{}
                                 : "; " + std::to_string(missing.size()) + " of " +
                                       std::to_string(p.runs.size()) + " runs are not committed (" +
                                       names + ")") +
                ": resume it to take them";
            return;
        }
        job.readings_used = used.size();
        session::RecordContext in;
        in.record = &r;
        in.plan = &p;
        in.station = &st;
        in.readings = std::move(used);
        in.static_chunks = job.static_chunks;
        in.flags = job.flags;
        in.virtual_clock = st.simulated;
        in.station_time_s = job.station_time_s;
        auto out = session::outputs_from_record(in);
        if (!out) {
            job.why = "cannot make the outputs: " + out.error().describe();
            return;
        }
        job.outputs = std::move(out).value();
    } catch (const InputError& e) {
        job.why = "cannot analyse the readings: " + e.summary();
    }
}

}  // namespace

std::optional<std::string> Server::reanalyse(const Json& id, const control::ReanalyseRequest& r,
                                             ReplyFn done) {
    if (reanalysing_) {
        return control::encode_error(id, ErrorCode::busy,
                                     "a session is being reanalysed; ask again in a moment");
    }
    auto rec = journal_.session(r.session);
    if (!rec) {
        return control::encode_error(id, ErrorCode::not_found, "no session '" + r.session + "'");
    }
    // Its thread ended but not yet reaped: the journal's state below decides.
    if (const auto* live = sessions_.find(r.session); live != nullptr && !live->done()) {
        return control::encode_error(
            id, ErrorCode::invalid_state,
            "session " + r.session + " is live: it makes its own results when it ends");
    }
    const journal::SessionState state = rec.value().state;
    if (state != journal::SessionState::broken && state != journal::SessionState::finished) {
        return control::encode_error(
            id, ErrorCode::invalid_state,
            "session " + r.session + " is " + std::string{journal::to_string(state)} +
                ": only a broken or finished session is reanalysed (resume an unfinished one)");
    }
    auto job = std::make_shared<ReanalyseJob>();
    job->record = std::move(rec).value();
    auto files = journal_.procedure_files(r.session);
    auto readings = journal_.readings(r.session);
    auto flags = journal_.flags(r.session);
    auto runs = journal_.committed_runs(r.session);
    if (!files || !readings || !flags || !runs) {
        return control::encode_error(id, ErrorCode::internal,
                                     "journal: cannot read the session's records");
    }
    job->files = std::move(files).value();
    job->readings = std::move(readings).value();
    if (auto chunks = journal_.static_chunks(r.session)) {
        job->static_chunks = std::move(chunks).value();
    } else {
        return control::encode_error(id, ErrorCode::internal, chunks.error().describe());
    }
    job->flags = std::move(flags).value();
    for (const auto& run : runs.value()) {
        job->committed.insert(run.run_key);
        job->station_time_s = std::max(job->station_time_s, run.end_station_time_s.value_or(0.0));
    }
    reanalysing_ = true;
    asio::post(compile_pool_, [this, done = std::move(done), id, job, by = r.operator_name] {
        try {
            analyse(*job);
        } catch (const std::exception& e) {
            job->why = std::string{"reanalyse failed: "} + e.what();
        }
        asio::post(io_, [this, done, id, job, by] {
            reanalysing_ = false;
            const std::string& s = job->record.id;
            if (!job->outputs) {
                done(control::encode_error(id, job->code, job->why));
                return;
            }
            const session::Outputs& out = *job->outputs;
            auto stored = journal_.store_results(s, out.results_json);
            if (stored) {
                stored = journal_.store_certificate(s, out.certificate_pdf, out.certificate_xml);
            }
            const std::string what = "by " + by + ": " + std::to_string(job->readings_used) +
                                     " readings analysed again from the journal; results and "
                                     "certificate stored";
            if (stored) {
                stored = journal_.mark_reanalysed(s, what);
            }
            if (!stored) {
                done(
                    control::encode_error(id, ErrorCode::invalid_state, stored.error().describe()));
                return;
            }
            spdlog::info("session {}: reanalysed {}", s, what);
            post_event(s, "reanalyse", Json{{"reason", what}});
            done(control::encode_ok(
                id, {{"session", s}, {"state", "finished"}, {"readings", job->readings_used}}));
        });
    });
    return std::nullopt;
}

}  // namespace gyrocal::daemon
