#include "gyrocal/runner/counter_follow.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace gyrocal::runner {

namespace {

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

std::optional<std::string> unseen_wrap(std::span<const drivers::GyroSample> samples, double rate_hz,
                                       double counts_per_s, double half_counts) {
    // Each sample's time as counter_follow.hpp says: its receipt, or earlier when the samples
    // after it came faster than the stream's spacing.
    std::vector<double> taken_s(samples.size());
    for (std::size_t i = samples.size(); i-- > 0;) {
        taken_s[i] = std::chrono::duration<double>(samples[i].t.time_since_epoch()).count();
        if (i + 1 < samples.size()) {
            // Sequences only rise within a stream; anything else gives no spacing to go by.
            const std::uint64_t a = samples[i].sequence;
            const std::uint64_t b = samples[i + 1].sequence;
            const double spacing_s = b > a ? static_cast<double>(b - a) / rate_hz : 0.0;
            taken_s[i] = std::min(taken_s[i], taken_s[i + 1] - spacing_s);
        }
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const auto& sample = samples[i];
        const double lost_s = (static_cast<double>(sample.lost_before) + 1.0) / rate_hz;
        if (lost_s * counts_per_s >= half_counts) {
            return std::to_string(sample.lost_before) +
                   " stream samples lost in a row during the move, " + num(lost_s) +
                   " s in which it turns by " + num(lost_s * counts_per_s) +
                   " counts, half its range or more";
        }
        if (i == 0) {
            continue;
        }
        const double gap_s = taken_s[i] - taken_s[i - 1];
        if (gap_s * counts_per_s >= half_counts) {
            return "the stream stalled for " + num(gap_s) + " s between samples " +
                   std::to_string(samples[i - 1].sequence) + " and " +
                   std::to_string(sample.sequence) + " (received at " +
                   num(std::chrono::duration<double>(samples[i - 1].t.time_since_epoch()).count()) +
                   " s and " +
                   num(std::chrono::duration<double>(sample.t.time_since_epoch()).count()) +
                   " s station time), in which it turns by " + num(gap_s * counts_per_s) +
                   " counts, half its range or more";
        }
    }
    return std::nullopt;
}

}  // namespace gyrocal::runner
