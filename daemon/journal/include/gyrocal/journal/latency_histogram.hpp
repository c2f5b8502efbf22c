#pragma once
// A fixed-bucket latency histogram, lock-free (docs/console.md "Metrics":
// gyrocal_journal_commit_duration_seconds). Any thread may observe(): the sessions' threads
// commit their readings and events, the event loop its own writes; any thread may take a
// snapshot() (the daemon's loop, for /metrics) while others observe.
//
// Buckets are Prometheus' `le` buckets: an observation of exactly a bound counts in that
// bound's bucket. The bounds are whole nanoseconds, so an observation (a steady_clock
// duration) is compared without rounding, and the sum is kept in nanoseconds (an integer:
// no lost additions, no atomic double).

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace gyrocal::journal {

namespace detail {
// Upper bounds in nanoseconds: 0.5 ms … 2.5 s; a last bucket (+Inf) holds the rest.
inline constexpr std::array<std::int64_t, 12> kLatencyBoundsNs{
    500'000,    1'000'000,   2'500'000,   5'000'000,   10'000'000,    25'000'000,
    50'000'000, 100'000'000, 250'000'000, 500'000'000, 1'000'000'000, 2'500'000'000};
// Both exact in a double, so each quotient is the double nearest the bound: 0.0005 is the
// literal 0.0005.
constexpr std::array<double, kLatencyBoundsNs.size()> latency_bounds_s() {
    std::array<double, kLatencyBoundsNs.size()> s{};
    for (std::size_t i = 0; i < s.size(); ++i) {
        s[i] = static_cast<double>(kLatencyBoundsNs[i]) / 1e9;
    }
    return s;
}
}  // namespace detail

class LatencyHistogram {
  public:
    static constexpr auto kBoundsNs = detail::kLatencyBoundsNs;
    static constexpr std::size_t kBuckets = kBoundsNs.size() + 1;  // + the +Inf bucket

    // What observe() has recorded, at one moment. `counts` are per bucket (not cumulative):
    // counts[i] the observations in (bound[i-1], bound[i]], the last one those above every
    // bound. `count` is their sum, so a renderer's +Inf bucket always equals it, even while
    // other threads observe; `sum_s` may then lag or lead by the observations in flight.
    struct Snapshot {
        std::array<double, kBoundsNs.size()> upper_bounds_s = detail::latency_bounds_s();
        std::array<std::uint64_t, kBuckets> counts{};
        double sum_s = 0.0;
        std::uint64_t count = 0;
    };

    LatencyHistogram() = default;
    LatencyHistogram(const LatencyHistogram&) = delete;
    LatencyHistogram& operator=(const LatencyHistogram&) = delete;

    // A negative duration (a clock that cannot go back does not make one) counts as 0.
    void observe(std::chrono::nanoseconds duration) noexcept;
    Snapshot snapshot() const noexcept;

  private:
    std::array<std::atomic<std::uint64_t>, kBuckets> counts_{};
    std::atomic<std::uint64_t> sum_ns_{0};
};

// The process's histogram of the journal's write transactions (Journal::commit_latency()).
LatencyHistogram& commit_latency_histogram() noexcept;

}  // namespace gyrocal::journal
