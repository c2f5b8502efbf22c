#include "gyrocal/daemon/session_registry.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace gyrocal::daemon {

session::Session* SessionRegistry::find(const std::string& id) const {
    const auto it = sessions_.find(id);
    return it == sessions_.end() ? nullptr : it->second.get();
}

session::Session* SessionRegistry::running_on(const std::string& station) const {
    for (const auto& [sid, s] : sessions_) {
        if (s->station() == station && !s->done()) {
            return s.get();
        }
    }
    return nullptr;
}

bool SessionRegistry::holds_station(const std::string& station) const {
    return std::any_of(sessions_.begin(), sessions_.end(),
                       [&](const auto& kv) { return kv.second->station() == station; });
}

void SessionRegistry::add(std::unique_ptr<session::Session> s) {
    const std::string id = s->id();
    sessions_.emplace(id, std::move(s));
}

journal::SessionState SessionRegistry::shown_state(const std::string& id,
                                                   journal::SessionState journalled,
                                                   std::string* reason) const {
    const auto it = unrecorded_.find(id);
    if (it == unrecorded_.end()) {
        return journalled;
    }
    if (reason != nullptr) {
        *reason = it->second.second + " (not yet recorded in the journal)";
    }
    return it->second.first;
}

void SessionRegistry::reap(journal::Journal& journal, bool stopping) {
    for (auto it = sessions_.begin(); it != sessions_.end();) {
        if (!it->second->done()) {
            ++it;
            continue;
        }
        it->second->join();
        const auto state = it->second->state();
        if (!stopping && (!journal::is_final(state) || !it->second->state_recorded())) {
            // Its thread could not record where it ended (no journal, a full disk): never
            // left "running" in the journal. Shown from memory until recorded.
            const bool final_state = journal::is_final(state);
            const std::string why = final_state
                                        ? it->second->reason()
                                        : "the session's thread ended: " + it->second->reason();
            const auto shown = final_state ? state : journal::SessionState::broken;
            const auto r = shown == journal::SessionState::broken
                               ? journal.mark_broken(it->first, why)
                               : journal.set_state(it->first, shown, why);
            if (!r) {
                spdlog::error("session {}: {} ({}), but the journal cannot record it yet: {}",
                              it->first, journal::to_string(shown), why, r.error().describe());
                unrecorded_[it->first] = {shown, why};
            }
        }
        it = sessions_.erase(it);
    }
}

void SessionRegistry::record_pending(journal::Journal& journal) {
    for (auto it = unrecorded_.begin(); it != unrecorded_.end();) {
        const auto& [state, reason] = it->second;
        const auto r = state == journal::SessionState::broken
                           ? journal.mark_broken(it->first, reason)
                           : journal.set_state(it->first, state, reason);
        if (r) {
            spdlog::info("session {}: its state {} is recorded now", it->first,
                         journal::to_string(state));
            it = unrecorded_.erase(it);
        } else {
            ++it;
        }
    }
}

void SessionRegistry::journal_lost(const std::string& why) {
    for (const auto& [id, s] : sessions_) {
        s->journal_lost(why);  // each session pauses once; a paused one is left as it is
    }
}

std::vector<std::pair<std::string, std::chrono::steady_clock::time_point>>
SessionRegistry::heartbeats() const {
    std::vector<std::pair<std::string, std::chrono::steady_clock::time_point>> out;
    for (const auto& [id, s] : sessions_) {
        out.emplace_back(id, s->heartbeat());
    }
    return out;
}

void SessionRegistry::shutdown_all() {
    for (auto& [id, s] : sessions_) {
        s->shutdown();
    }
    for (auto& [id, s] : sessions_) {
        s->join();
        spdlog::info("session {}: checkpointed ({})", id, journal::to_string(s->state()));
    }
    sessions_.clear();
}

}  // namespace gyrocal::daemon
