#include "gyrocal/journal/latency_histogram.hpp"

#include <algorithm>

namespace gyrocal::journal {

void LatencyHistogram::observe(std::chrono::nanoseconds duration) noexcept {
    const std::int64_t ns = std::max<std::int64_t>(duration.count(), 0);
    // The first bound >= ns (`le`: a bound is its own bucket's), else the +Inf bucket.
    const auto it = std::lower_bound(kBoundsNs.begin(), kBoundsNs.end(), ns);
    const auto bucket = static_cast<std::size_t>(it - kBoundsNs.begin());
    // Relaxed: each counter is exact on its own; a snapshot does not need them to agree with
    // one another at an instant (Snapshot's comment).
    counts_[bucket].fetch_add(1, std::memory_order_relaxed);
    sum_ns_.fetch_add(static_cast<std::uint64_t>(ns), std::memory_order_relaxed);
}

LatencyHistogram::Snapshot LatencyHistogram::snapshot() const noexcept {
    Snapshot s;  // its bounds: detail::latency_bounds_s()
    for (std::size_t i = 0; i < kBuckets; ++i) {
        s.counts[i] = counts_[i].load(std::memory_order_relaxed);
        s.count += s.counts[i];
    }
    s.sum_s = static_cast<double>(sum_ns_.load(std::memory_order_relaxed)) / 1e9;
    return s;
}

LatencyHistogram& commit_latency_histogram() noexcept {
    // One for the process, not one per Journal: every session opens its own connection to the
    // daemon's one journal file (one daemon per journal, docs/daemon.md "The daemon: `gyrocald`"),
    // and a connection closes with its session, so only a process-wide histogram covers every
    // commit since the daemon started, as a Prometheus histogram must (its counts never go down).
    static LatencyHistogram histogram;
    return histogram;
}

}  // namespace gyrocal::journal
