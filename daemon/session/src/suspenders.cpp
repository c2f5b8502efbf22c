#include "gyrocal/session/suspenders.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gyrocal::session {

namespace {

std::string fmt(const char* format, double a, double b, double c) {
    char buf[160];
    std::snprintf(buf, sizeof buf, format, a, b, c);
    return buf;
}

}  // namespace

std::string_view to_string(Condition c) {
    switch (c) {
        case Condition::temperature:
            return "temperature";
        case Condition::drift:
            return "drift";
        case Condition::humidity:
            return "humidity";
        case Condition::link:
            return "link";
    }
    return "unknown";
}

bool Suspenders::is_active(Condition c) const {
    return std::any_of(active_.begin(), active_.end(),
                       [&](const Tripped& t) { return t.condition == c; });
}

void Suspenders::trip(Condition c, double t_s, std::string reason, std::vector<Tripped>& out) {
    if (is_active(c)) {
        return;
    }
    active_.push_back({c, reason, t_s});
    out.push_back(active_.back());
}

void Suspenders::clear(Condition c, double t_s) {
    const auto before = active_.size();
    std::erase_if(active_, [&](const Tripped& t) { return t.condition == c; });
    if (active_.size() != before) {
        (c == Condition::link ? last_link_clear_s_ : last_clear_s_) = t_s;
    }
}

std::optional<double> Suspenders::drift_c_h(double t_s) const {
    // The change over the window, from the oldest reading at least a window old; none until
    // the history spans a window.
    if (history_.empty() || t_s - history_.front().t_s < limits_.drift_window_s) {
        return std::nullopt;
    }
    const Sample* base = &history_.front();
    for (const auto& s : history_) {
        if (t_s - s.t_s >= limits_.drift_window_s) {
            base = &s;
        }
    }
    const double dt_h = (t_s - base->t_s) / 3600.0;
    return std::abs(history_.back().temperature_c - base->temperature_c) / dt_h;
}

std::vector<Tripped> Suspenders::observe(double t_s, double temperature_c, double humidity_pct) {
    std::vector<Tripped> tripped;
    history_.push_back({t_s, temperature_c});
    while (history_.size() > 2 && t_s - history_[1].t_s >= limits_.drift_window_s) {
        history_.pop_front();  // keep one reading at least a window old
    }
    const auto& l = limits_;
    if (temperature_c < l.temperature_low_c || temperature_c > l.temperature_high_c) {
        trip(Condition::temperature, t_s,
             fmt("temperature %.2f degC outside %.1f to %.1f degC (clause 6.2)", temperature_c,
                 l.temperature_low_c, l.temperature_high_c),
             tripped);
    } else if (temperature_c >= l.temperature_low_c + l.temperature_hysteresis_c &&
               temperature_c <= l.temperature_high_c - l.temperature_hysteresis_c) {
        clear(Condition::temperature, t_s);
    }
    if (const auto drift = drift_c_h(t_s)) {
        if (*drift > l.max_drift_c_h) {
            trip(Condition::drift, t_s,
                 fmt("temperature changing %.2f degC/h over %.0f s, beyond %.1f degC/h "
                     "(clause 6.2)",
                     *drift, l.drift_window_s, l.max_drift_c_h),
                 tripped);
        } else if (*drift <= l.max_drift_c_h - l.drift_hysteresis_c_h) {
            clear(Condition::drift, t_s);
        }
    }
    if (humidity_pct < l.humidity_low_pct || humidity_pct > l.humidity_high_pct) {
        trip(Condition::humidity, t_s,
             fmt("humidity %.1f %% outside %.0f to %.0f %% (clause 6.2)", humidity_pct,
                 l.humidity_low_pct, l.humidity_high_pct),
             tripped);
    } else if (humidity_pct >= l.humidity_low_pct + l.humidity_hysteresis_pct &&
               humidity_pct <= l.humidity_high_pct - l.humidity_hysteresis_pct) {
        clear(Condition::humidity, t_s);
    }
    return tripped;
}

void Suspenders::link_lost(double t_s, std::string reason) {
    std::vector<Tripped> ignored;
    trip(Condition::link, t_s, std::move(reason), ignored);
}

void Suspenders::link_restored(double t_s) {
    clear(Condition::link, t_s);
}

bool Suspenders::settled(double t_s) const {
    if (!active_.empty()) {
        return false;
    }
    // Each cause keeps its own settle (issue 24.2): a cable's blip costs link_settle_s, not
    // the laboratory's settle_s.
    // A microsecond's tolerance: station time summed from sleep slices must not miss a settle
    // by a rounding error and cost another poll.
    constexpr double kEps = 1e-6;
    const bool lab = !last_clear_s_ || t_s - *last_clear_s_ >= limits_.settle_s - kEps;
    const bool link =
        !last_link_clear_s_ || t_s - *last_link_clear_s_ >= limits_.link_settle_s - kEps;
    return lab && link;
}

}  // namespace gyrocal::session
