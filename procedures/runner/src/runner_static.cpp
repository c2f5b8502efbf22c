// The static record (issue 27 item 1): the gyro's stream at rest, handed over in chunks, each
// committed before the next is taken (runner.hpp StaticChunk for the segments).
#include <cmath>
#include <cstdio>

#include "gyrocal/runner/runner.hpp"

namespace gyrocal::runner {

namespace {

// Drained ten times a second, as a followed move is (runner.cpp kFollowDrain): a CAN receive
// queue left unread overflows in about a second at 100 Hz.
constexpr auto kDrain = std::chrono::milliseconds{100};
// Beyond the samples' due time, how long a silent stream is waited for before the record
// stops: a DAQ that stopped streaming is a lost device, not a quiet one.
constexpr double kStallS = 5.0;

std::string where(const engine::Op& op) {
    return op.where.describe() + ": ";
}

}  // namespace

Result<void> Runner::static_record(const engine::StaticRecord& r, const engine::Op& op) {
    const StaticResume resume = static_resume_ ? static_resume_(op.run, r.record) : StaticResume{};
    const double interval = 1.0 / r.rate_hz;
    const auto total = static_cast<std::int64_t>(
        std::llround(std::max(0.0, r.duration_s - resume.recorded_s) * r.rate_hz));
    if (total <= 0) {
        return {};  // every sample is in the journal already (a crash before the run's commit)
    }
    const std::size_t index = static_cast<std::size_t>(&op - plan_.ops.data());
    const auto began = clock_.now();
    if (auto st = devices_.gyro->start_stream(r.rate_hz); !st) {
        return make_error(st.error().code, where(op) + st.error().message);
    }
    StaticChunk chunk;
    chunk.run = op.run;
    chunk.record = r.record;
    chunk.segment = resume.next_segment;
    chunk.rate_hz = r.rate_hz;
    std::int64_t in_segment = 0;  // samples of the segment handed over or in `chunk`
    std::int64_t taken = 0;       // samples of this record call, over its segments
    const auto flush = [&]() -> Result<void> {
        if (chunk.counts.empty()) {
            return {};
        }
        if (static_chunk_) {
            if (auto c = static_chunk_(chunk); !c) {
                return make_error(c.error().code, where(op) + c.error().message);
            }
        }
        chunk.first_sample += static_cast<std::int64_t>(chunk.counts.size());
        ++chunk.chunk;
        chunk.counts.clear();
        return {};
    };
    const auto stop = [&](Result<void> r0) -> Result<void> {
        (void)devices_.gyro->stop_stream();
        if (auto f = flush(); !f && r0) {
            return f;  // a pause keeps what was taken: the partial chunk is committed
        }
        return r0;
    };
    auto last_sample = clock_.now();
    bool warned_warmup = false;
    while (taken < total) {
        if (auto i = check_interrupt(); !i) {
            return stop(i);
        }
        clock_.sleep_for(std::chrono::duration_cast<Clock::duration>(kDrain));
        auto samples = devices_.gyro->take_samples();
        if (!samples) {
            return stop(make_error(samples.error().code, where(op) + samples.error().message));
        }
        for (const drivers::GyroSample& s : samples.value()) {
            if (taken >= total) {
                break;
            }
            if (s.status.fault) {
                return stop(make_error(Errc::fault, where(op) + devices_.gyro->name() +
                                                        ": the instrument reports a fault "
                                                        "during the static record"));
            }
            if ((s.lost_before > 0 || s.lost_unknown()) && in_segment > 0) {
                // A gap in the stream: what came before is a segment of its own.
                std::string lost = s.lost_unknown() ? std::string{"an unknown number of"}
                                                    : std::to_string(s.lost_before);
                flag("static_gap", where(op) + lost + " stream sample(s) lost after sample " +
                                       std::to_string(in_segment) + " of segment " +
                                       std::to_string(chunk.segment) +
                                       "; the record goes on as a new segment");
                if (auto f = flush(); !f) {
                    return stop(f);
                }
                ++chunk.segment;
                chunk.chunk = 0;
                chunk.first_sample = 0;
                in_segment = 0;
            }
            if (s.status.warmup && !warned_warmup) {
                warned_warmup = true;
                flag("gyro_warmup", where(op) +
                                        "the instrument reported warm-up during the "
                                        "static record");
            }
            if (chunk.counts.empty()) {
                chunk.t0_s = seconds_between(Clock::time_point{}, s.t);
            }
            chunk.counts.push_back(s.counts);
            ++in_segment;
            ++taken;
            last_sample = clock_.now();
            if (chunk.counts.size() >= engine::kStaticChunkSamples) {
                if (auto f = flush(); !f) {
                    return stop(f);
                }
            }
        }
        report_progress(index, seconds_between(began, clock_.now()), false);
        if (seconds_between(last_sample, clock_.now()) > kStallS + interval) {
            return stop(make_error(Errc::timeout,
                                   where(op) + devices_.gyro->name() + ": no stream sample for " +
                                       std::to_string(static_cast<int>(kStallS)) + " s at " +
                                       std::to_string(static_cast<int>(r.rate_hz)) +
                                       " Hz during the static record"));
        }
    }
    return stop({});
}

}  // namespace gyrocal::runner
