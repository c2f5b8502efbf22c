// A session's static records (issue 27 item 1): each chunk the runner hands over is one chained
// row of the journal, durable before the runner takes the next, so a kill -9 loses at most the
// chunk being filled; a record whose run restarts resumes as a new segment (runner.hpp).
#include <algorithm>

#include "gyrocal/runner/runner.hpp"
#include "gyrocal/session/session.hpp"

namespace gyrocal::session {

namespace {

// As session.cpp's: a journal that cannot write pauses the session with the reason.
Error journal_fault(const Error& e) {
    return make_error(Errc::fault,
                      e.message.rfind("journal", 0) == 0 ? e.message : "journal: " + e.message);
}

}  // namespace

Result<void> Session::on_static_chunk(const runner::StaticChunk& c) {
    journal::StaticChunkRecord r;
    r.run_key = config_.plan.runs[c.run].key;
    r.record = static_cast<std::int64_t>(c.record);
    r.segment = c.segment;
    r.chunk = c.chunk;
    r.first_sample = c.first_sample;
    r.rate_hz = c.rate_hz;
    r.t0_s = c.t0_s;
    r.counts = c.counts;
    if (auto w = journal_->commit_static_chunk(id(), r); !w) {
        return journal_fault(w.error());
    }
    return {};
}

runner::StaticResume Session::on_static_resume(std::size_t /*run*/, std::size_t record) {
    runner::StaticResume out;
    const auto chunks = journal_->static_chunks(id());
    if (!chunks) {
        return out;  // the next commit meets the same journal and faults the session there
    }
    for (const auto& c : chunks.value()) {
        if (c.record == static_cast<std::int64_t>(record)) {
            out.next_segment = std::max(out.next_segment, c.segment + 1);
            out.recorded_s += static_cast<double>(c.counts.size()) / c.rate_hz;
        }
    }
    return out;
}

}  // namespace gyrocal::session
