#include "gyrocal/alerts/debouncer.hpp"

#include <algorithm>

namespace gyrocal::alerts {

Debouncer::Debouncer(std::size_t per_window, Duration window)
    : per_window_(std::max<std::size_t>(1, per_window)), window_(window) {}

void Debouncer::expire(PerSession& s, TimePoint now) const {
    // An alert sent at t occupies the window [t, t + window): at t + window it has left.
    while (!s.sent.empty() && now - s.sent.front() >= window_) {
        s.sent.pop_front();
    }
}

bool Debouncer::summary_due(const PerSession& s, TimePoint now) const {
    // One summary per window at most: the places it leaves go to new alerts, so a link that
    // flaps for an hour still shows its newest alerts, not a summary of one alert a place.
    return !s.held.empty() && s.sent.size() < per_window_ &&
           (!s.last_summary || now - *s.last_summary >= window_);
}

Debouncer::Decision Debouncer::admit(const std::string& session, const std::string& kind,
                                     TimePoint now) {
    PerSession& s = sessions_[session];
    expire(s, now);
    Decision d;
    if (summary_due(s, now)) {
        d.summary = std::move(s.held);
        s.held.clear();
        s.sent.push_back(now);
        s.last_summary = now;
    }
    if (s.sent.size() < per_window_) {
        d.send = true;
        s.sent.push_back(now);
    } else {
        ++s.held[kind];
    }
    return d;
}

std::vector<std::pair<std::string, Debouncer::HeldBack>> Debouncer::flush(TimePoint now) {
    std::vector<std::pair<std::string, HeldBack>> due;
    for (auto& [session, s] : sessions_) {
        expire(s, now);
        if (summary_due(s, now)) {
            due.emplace_back(session, std::move(s.held));
            s.held.clear();
            s.sent.push_back(now);
            s.last_summary = now;
        }
    }
    return due;
}

void Debouncer::forget_if_idle(const std::string& session, TimePoint now) {
    const auto it = sessions_.find(session);
    if (it == sessions_.end()) {
        return;
    }
    expire(it->second, now);
    if (it->second.sent.empty() && it->second.held.empty()) {
        sessions_.erase(it);
    }
}

}  // namespace gyrocal::alerts
