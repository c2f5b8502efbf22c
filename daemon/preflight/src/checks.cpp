#include "gyrocal/preflight/checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace gyrocal::preflight {

namespace {

std::string fixed(double v, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    return buf;
}

// "3 h 05 min", "42 min", "12 s".
std::string span(double s) {
    if (s < 60.0) {
        return fixed(s, 0) + " s";
    }
    const auto minutes = static_cast<long long>(std::lround(s / 60.0));
    if (minutes < 60) {
        return std::to_string(minutes) + " min";
    }
    char buf[64];
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", minutes / 60, minutes % 60);
    return buf;
}

std::string mib(std::uint64_t bytes) {
    return fixed(static_cast<double>(bytes) / (1024.0 * 1024.0), 1) + " MiB";
}

std::string utc_format(double unix_s, const char* format) {
    const auto t = static_cast<std::time_t>(std::floor(unix_s));
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, format, &tm);
    return buf;
}

}  // namespace

const char* to_string(Outcome outcome) {
    switch (outcome) {
        case Outcome::ok:
            return "ok";
        case Outcome::fail:
            return "FAIL";
        case Outcome::na:
            return "n/a";
    }
    return "?";
}

bool Report::passed() const {
    return std::none_of(lines.begin(), lines.end(),
                        [](const CheckLine& l) { return l.outcome == Outcome::fail; });
}

std::string Report::failures() const {
    std::string out;
    for (const auto& l : lines) {
        if (l.outcome == Outcome::fail) {
            out += (out.empty() ? "" : "; ") + l.name + ": " + l.reason;
        }
    }
    return out;
}

std::string Report::text() const {
    std::string out;
    for (const auto& l : lines) {
        char head[32];
        std::snprintf(head, sizeof head, "%-5s %-12s ", to_string(l.outcome), l.name.c_str());
        out += head + l.reason + "\n";
    }
    return out;
}

std::string utc_date(double unix_s) {
    return utc_format(unix_s, "%Y-%m-%d");
}

std::string utc_minute(double unix_s) {
    return utc_format(unix_s, "%Y-%m-%d %H:%M UTC");
}

CheckLine check_standards(const std::vector<station::StandardIdentity>& standards,
                          const std::string& end_date) {
    CheckLine line{"standards", Outcome::ok, ""};
    std::string earliest;
    std::size_t dated = 0;
    for (const auto& s : standards) {
        if (!s.due.empty()) {
            ++dated;
            if (earliest.empty() || s.due < earliest) {
                earliest = s.due;
            }
        }
    }
    if (dated == 0) {
        line.outcome = Outcome::na;
        line.reason = "the station file states no standard with a due date";
        return line;
    }
    // 17025 6.4.7: a standard is used only in date; the run uses it until its planned end.
    for (const auto& s : station::standards_due(standards, end_date)) {
        line.outcome = Outcome::fail;
        line.reason += (line.reason.empty() ? "" : "; ") + s.role + " " + s.manufacturer + " " +
                       s.model + " serial " + s.serial + " is due " + s.due +
                       ", before the run's planned end " + end_date;
    }
    if (line.outcome == Outcome::ok) {
        line.reason = std::to_string(dated) + " standard" + (dated == 1 ? "" : "s") +
                      " in date until the planned end " + end_date + " (the first due " + earliest +
                      ")";
    }
    return line;
}

std::uint64_t bytes_needed(std::uint64_t readings) {
    return kMarginFactor *
               (readings * kBytesPerReading + kDocumentsPerSession * kBytesPerDocument) +
           kMarginBytes;
}

CheckLine check_disk(const std::string& where, std::uint64_t free_bytes, std::uint64_t readings) {
    const std::uint64_t need = bytes_needed(readings);
    const std::string estimate = std::to_string(readings) + " readings × 4 KiB + " +
                                 std::to_string(kDocumentsPerSession) +
                                 " documents × 4 MiB, twice, + 64 MiB margin = " + mib(need);
    if (free_bytes < need) {
        return {"disk", Outcome::fail,
                where + " has " + mib(free_bytes) + " free, the session needs " + estimate};
    }
    return {"disk", Outcome::ok, where + " has " + mib(free_bytes) + " free; needs " + estimate};
}

std::optional<bool> parse_ntp_synchronized(const std::string& text) {
    std::string t = text;
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) {
        t.pop_back();
    }
    const std::string key = "NTPSynchronized=";
    if (t.rfind(key, 0) == 0) {
        t = t.substr(key.size());
    }
    if (t == "yes") {
        return true;
    }
    if (t == "no") {
        return false;
    }
    return std::nullopt;
}

CheckLine check_clock(const ClockStatus& status) {
    if (!status.synchronised) {
        return {"clock", Outcome::fail,
                "cannot tell whether the clock is synchronised (" + status.source +
                    (status.detail.empty() ? "" : ": " + status.detail) + ")"};
    }
    if (!*status.synchronised) {
        return {"clock", Outcome::fail,
                "the clock is not synchronised (" + status.source +
                    "): the journal's and the certificate's times would not be traceable"};
    }
    return {"clock", Outcome::ok, "synchronised (" + status.source + ")"};
}

namespace {

bool in_band(double t, const EnvironmentLimits& l) {
    return std::fabs(t - l.temperature_c) <= l.temperature_tolerance_c;
}

std::string band(const EnvironmentLimits& l) {
    return "(" + fixed(l.temperature_c, 0) + " ± " + fixed(l.temperature_tolerance_c, 0) + ") °C";
}

}  // namespace

CheckLine check_environment_now(const std::optional<EnvironmentSample>& now,
                                const EnvironmentLimits& limits) {
    if (!now) {
        return {"environment", Outcome::na, "the station has no environment sensor"};
    }
    const std::string read =
        fixed(now->temperature_c, 2) + " °C, " + fixed(now->humidity_pct, 0) + " % RH";
    if (!in_band(now->temperature_c, limits)) {
        return {"environment", Outcome::fail,
                read + ": the temperature is outside " + band(limits) + " (clause 6.2)"};
    }
    if (now->humidity_pct < limits.humidity_low_pct ||
        now->humidity_pct > limits.humidity_high_pct) {
        return {"environment", Outcome::fail,
                read + ": the humidity is outside " + fixed(limits.humidity_low_pct, 0) + " %–" +
                    fixed(limits.humidity_high_pct, 0) + " % (clause 6.2)"};
    }
    return {"environment", Outcome::ok, read + " now, within clause 6.2's limits"};
}

CheckLine check_soak(const std::vector<EnvironmentSample>& history, double now_unix_s,
                     bool available, const EnvironmentLimits& limits) {
    const std::string rule = "clause 6.2: " + band(limits) + ", at most " +
                             fixed(limits.max_change_c_per_h, 0) + " °C/h, for " +
                             span(limits.soak_s) + " before the work";
    if (!available) {
        return {"soak", Outcome::fail,
                "no environment history here (gyrocald keeps it while it runs; ask the daemon); " +
                    rule + " cannot be shown (--override to start anyway)"};
    }
    const double from = now_unix_s - limits.soak_s;
    std::vector<EnvironmentSample> window;
    for (const auto& s : history) {
        if (s.unix_s >= from && s.unix_s <= now_unix_s) {
            window.push_back(s);
        }
    }
    if (window.empty()) {
        return {"soak", Outcome::fail,
                "the station has no environment history for the last " + span(limits.soak_s) +
                    "; " + rule + " cannot be shown (--override to start anyway)"};
    }
    // Covered: the samples reach back to the soak's start and have no hole.
    double covered_from = window.front().unix_s;
    if (covered_from - from > limits.max_gap_s) {
        return {"soak", Outcome::fail,
                "the environment history covers only the last " + span(now_unix_s - covered_from) +
                    " of the " + span(limits.soak_s) + " soak (" + rule + ")"};
    }
    for (std::size_t i = 1; i < window.size(); ++i) {
        const double gap = window[i].unix_s - window[i - 1].unix_s;
        if (gap > limits.max_gap_s) {
            return {"soak", Outcome::fail,
                    "the environment history has a gap of " + span(gap) + " ending " +
                        span(now_unix_s - window[i].unix_s) + " ago (" + rule + ")"};
        }
    }
    if (now_unix_s - window.back().unix_s > limits.max_gap_s) {
        return {"soak", Outcome::fail,
                "the last environment sample is " + span(now_unix_s - window.back().unix_s) +
                    " old (" + rule + ")"};
    }
    // The band: the first sample outside it is when the laboratory left it.
    for (const auto& s : window) {
        if (!in_band(s.temperature_c, limits)) {
            return {"soak", Outcome::fail,
                    "the temperature left " + band(limits) + " " + span(now_unix_s - s.unix_s) +
                        " ago (" + fixed(s.temperature_c, 2) + " °C at " + utc_minute(s.unix_s) +
                        "; " + rule + ")"};
        }
    }
    // The change: over any hour of the soak.
    double largest = 0.0;
    for (std::size_t i = 0; i < window.size(); ++i) {
        for (std::size_t j = i + 1; j < window.size(); ++j) {
            if (window[j].unix_s - window[i].unix_s > 3600.0) {
                break;
            }
            const double change = std::fabs(window[j].temperature_c - window[i].temperature_c);
            if (change > limits.max_change_c_per_h) {
                return {"soak", Outcome::fail,
                        "the temperature changed " + fixed(change, 2) + " °C within an hour, " +
                            span(now_unix_s - window[j].unix_s) + " ago (" + rule + ")"};
            }
            largest = std::max(largest, change);
        }
    }
    const auto [lo, hi] = std::minmax_element(
        window.begin(), window.end(),
        [](const auto& a, const auto& b) { return a.temperature_c < b.temperature_c; });
    return {"soak", Outcome::ok,
            span(now_unix_s - covered_from) + " of history, " + fixed(lo->temperature_c, 2) + "–" +
                fixed(hi->temperature_c, 2) + " °C, at most " + fixed(largest, 2) +
                " °C within an hour (" + rule + ")"};
}

CheckLine check_planned_end(double now_unix_s, double estimate_s) {
    return {"end", Outcome::ok,
            utc_minute(now_unix_s + estimate_s) + ", in " + span(estimate_s) +
                " (the plan's estimate)"};
}

}  // namespace gyrocal::preflight
