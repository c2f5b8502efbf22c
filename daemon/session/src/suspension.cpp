// Waiting out a suspension (issue 24.2): each cause resumes on its own terms. A lost link
// is retried every link_poll_s and is back only when its devices reconnect and answer a
// status read, then holds for link_settle_s; the laboratory's conditions hold for settle_s.
#include <spdlog/spdlog.h>

#include <algorithm>

#include "gyrocal/runner/device_lifecycle.hpp"
#include "gyrocal/session/session.hpp"

namespace gyrocal::session {

bool Session::reconnect_devices() {
    // The device lifecycle's restart (device_lifecycle.hpp): what is not active is disconnected
    // and brought up again. One try per poll: wait_suspended() is the retry, every poll_s.
    runner::LifecyclePolicy policy;
    policy.restart = true;
    const auto failed = runner::bring_up(devices_.all(), policy, clock_.get());
    // The failure is kept and logged once per distinct error (the suspension's reason names
    // the link that was lost; this says why it is not back yet).
    const std::string why = failed ? failed->error().describe() : "";
    if (why != reconnect_error_ && config_.device_log) {
        if (failed) {
            config_.device_log->warn("session {}: reconnect failed: {}", id(), why);
        } else {
            config_.device_log->info("session {}: devices reconnected", id());
        }
    }
    reconnect_error_ = why;
    return !failed;
}

bool Session::wait_suspended() {
    refresh_device_status();  // status shows the lost device and its last error meanwhile
    while (true) {
        // A lost link is retried every link_poll_s (its own cause, issue 24.2); the
        // laboratory is read every poll_s.
        const auto& lim = config_.suspenders;
        const bool link_down = suspenders_.link_down();
        if (!nap(link_down ? lim.link_poll_s : std::min(lim.poll_s, lim.link_poll_s))) {
            return false;
        }
        const double now = station_now();
        bool link_ok = true;
        if (link_down) {
            // Back means reconnected and answering: a link that accepts a connection but
            // carries nothing (a dead peer behind a gateway) is still down.
            link_ok = reconnect_devices() && devices_answer();
            refresh_device_status();
            if (link_ok) {
                suspenders_.link_restored(now);
            }
        }
        if (link_ok) {
            poll_laboratory(link_down);
        }
        show_suspenders();
        if (!suspenders_.link_down() && suspenders_.settled(now)) {
            return true;
        }
    }
}

bool Session::devices_answer() {
    if (devices_.turntable) {
        if (const auto st = devices_.turntable->status(); !st) {
            reconnect_error_ = devices_.turntable->name() + ": " + st.error().describe();
            return false;
        }
    }
    return true;
}

void Session::show_suspenders() {
    const std::lock_guard lock(mutex_);
    std::vector<ShownSuspender> shown;
    for (const auto& t : suspenders_.active()) {
        shown.push_back({t, false});
    }
    if (state_ == journal::SessionState::suspended) {
        for (const auto& old : suspended_by_) {
            if (std::none_of(shown.begin(), shown.end(), [&](const ShownSuspender& x) {
                    return x.tripped.condition == old.tripped.condition;
                })) {
                shown.push_back({old.tripped, true});
            }
        }
    }
    suspended_by_ = std::move(shown);
}

}  // namespace gyrocal::session
