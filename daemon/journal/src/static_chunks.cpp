// The static records' chunks (issue 27 item 1): written one chunk a transaction and linked into
// the session's chain like a reading, read back by record, segment and chunk, and joined into
// the gap-free segments static.csv and the Allan analysis take.
#include <algorithm>
#include <cstdio>

#include "chain.hpp"
#include "gyrocal/journal/journal.hpp"
#include "queries.hpp"
#include "sqlite.hpp"

namespace gyrocal::journal {

using namespace detail;

namespace {

// Little-endian int64, whatever the host's order, so a journal reads the same anywhere.
std::vector<std::uint8_t> encode_counts(const std::vector<std::int64_t>& counts) {
    std::vector<std::uint8_t> out;
    out.reserve(counts.size() * 8);
    for (const std::int64_t c : counts) {
        auto u = static_cast<std::uint64_t>(c);
        for (int b = 0; b < 8; ++b) {
            out.push_back(static_cast<std::uint8_t>(u & 0xFFU));
            u >>= 8U;
        }
    }
    return out;
}

std::vector<std::int64_t> decode_counts(const std::vector<std::uint8_t>& bytes) {
    std::vector<std::int64_t> out;
    out.reserve(bytes.size() / 8);
    for (std::size_t i = 0; i + 8 <= bytes.size(); i += 8) {
        std::uint64_t u = 0;
        for (std::size_t b = 8; b-- > 0;) {
            u = (u << 8U) | bytes[i + b];
        }
        out.push_back(static_cast<std::int64_t>(u));
    }
    return out;
}

}  // namespace

Result<void> Journal::commit_static_chunk(std::string_view session_id, const StaticChunkRecord& c) {
    return guard([&] {
        Transaction tx(db_.get(), path_, &file_);
        const auto state = run_state(db_.get(), path_, session_id, c.run_key);
        if (!state) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, c.run_key) + " was not begun");
        }
        if (*state == RunState::committed) {
            fail(Errc::invalid_state,
                 prefix(path_) + describe_run(session_id, c.run_key) + " is already committed");
        }
        if (c.counts.empty() || !(c.rate_hz > 0.0)) {
            fail(Errc::invalid_state, prefix(path_) + "a static chunk needs samples and a rate");
        }
        Statement s(db_.get(), path_,
                    "INSERT INTO static_chunks (session_id, run_key, record, segment, chunk, "
                    "first_sample, samples, rate_hz, t0_s, counts, host_time) "
                    "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        s.text(1, session_id)
            .text(2, c.run_key)
            .integer(3, c.record)
            .integer(4, c.segment)
            .integer(5, c.chunk)
            .integer(6, c.first_sample)
            .integer(7, static_cast<std::int64_t>(c.counts.size()))
            .real(8, c.rate_hz)
            .opt_real(9, c.t0_s)
            .blob(10, encode_counts(c.counts))
            .text(11, c.host_time.empty() ? utc_now() : c.host_time);
        s.run();  // UNIQUE (session_id, record, segment, chunk): a chunk is never stored twice
        link_row(db_.get(), path_, kStaticChunks, sqlite3_last_insert_rowid(db_.get()), session_id);
        tx.commit();
    });
}

Result<std::vector<StaticChunkRecord>> Journal::static_chunks(std::string_view session_id) const {
    return guard([&] {
        Statement s(db_.get(), path_,
                    "SELECT run_key, record, segment, chunk, first_sample, rate_hz, t0_s, counts, "
                    "host_time FROM static_chunks WHERE session_id = ? "
                    "ORDER BY record, segment, chunk");
        s.text(1, session_id);
        std::vector<StaticChunkRecord> out;
        while (s.step()) {
            StaticChunkRecord c;
            c.run_key = s.column_text(0);
            c.record = s.column_integer(1);
            c.segment = s.column_integer(2);
            c.chunk = s.column_integer(3);
            c.first_sample = s.column_integer(4);
            c.rate_hz = s.column_real(5);
            c.t0_s = s.column_opt_real(6);
            c.counts = decode_counts(s.column_blob(7));
            c.host_time = s.column_text(8);
            out.push_back(std::move(c));
        }
        return out;
    });
}

Result<std::vector<StaticSegment>> join_static_chunks(
    const std::vector<StaticChunkRecord>& chunks) {
    std::vector<StaticSegment> out;
    for (const auto& c : chunks) {
        const bool same =
            !out.empty() && out.back().record == c.record && out.back().segment == c.segment;
        if (!same) {
            if (c.first_sample != 0) {
                return make_error(Errc::invalid_state,
                                  "static record " + std::to_string(c.record) + " segment " +
                                      std::to_string(c.segment) + " starts at sample " +
                                      std::to_string(c.first_sample) + ", not 0");
            }
            out.push_back({c.record, c.segment, c.rate_hz, c.t0_s, {}});
        }
        StaticSegment& s = out.back();
        if (c.first_sample != static_cast<std::int64_t>(s.counts.size()) ||
            c.rate_hz != s.rate_hz) {
            return make_error(Errc::invalid_state,
                              "static record " + std::to_string(c.record) + " segment " +
                                  std::to_string(c.segment) + ": chunk " + std::to_string(c.chunk) +
                                  " starts at sample " + std::to_string(c.first_sample) +
                                  ", the segment holds " + std::to_string(s.counts.size()));
        }
        s.counts.insert(s.counts.end(), c.counts.begin(), c.counts.end());
    }
    return out;
}

std::optional<StaticSegment> longest_segment(const std::vector<StaticSegment>& segments,
                                             std::int64_t record) {
    const StaticSegment* best = nullptr;
    for (const auto& s : segments) {
        if (s.record == record && (best == nullptr || s.counts.size() > best->counts.size())) {
            best = &s;
        }
    }
    return best ? std::optional{*best} : std::nullopt;
}

std::string static_csv(const StaticSegment& segment, std::size_t from, std::size_t count) {
    const std::size_t n = segment.counts.size();
    const std::size_t end = from >= n ? n : from + std::min(count, n - from);
    std::string out = from == 0 ? "t_s,gyro_counts\n" : "";
    out.reserve(out.size() + (end > from ? end - from : 0) * 20);
    char buf[64];
    for (std::size_t i = from; i < end; ++i) {
        // t_s from the index, never summed: the interval stays exactly constant.
        std::snprintf(buf, sizeof buf, "%.10g,%lld\n", static_cast<double>(i) / segment.rate_hz,
                      static_cast<long long>(segment.counts[i]));
        out += buf;
    }
    return out;
}

}  // namespace gyrocal::journal
