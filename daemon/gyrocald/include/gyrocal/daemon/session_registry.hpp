#pragma once
// The daemon's live sessions (session::Session, one thread each; one per station) by id, and
// the final states of ended sessions that the journal could not take yet (a full disk), which
// every reply shows from memory until they are recorded. On the event loop only.

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "gyrocal/journal/journal.hpp"
#include "gyrocal/session/session.hpp"

namespace gyrocal::daemon {

class SessionRegistry {
  public:
    using Live = std::map<std::string, std::unique_ptr<session::Session>>;

    const Live& live() const { return sessions_; }
    // The session `id` while the daemon holds it (its thread may have ended, not yet reaped).
    session::Session* find(const std::string& id) const;
    // The session whose thread still runs on `station`; null when the station is free.
    session::Session* running_on(const std::string& station) const;
    // Any session held for `station`, running or ended and not yet reaped (resume's check).
    bool holds_station(const std::string& station) const;
    void add(std::unique_ptr<session::Session> s);

    // A session that is not live, as the journal has it (`journalled`), corrected by a state
    // not yet recorded; `reason` gains " (not yet recorded in the journal)" then.
    journal::SessionState shown_state(const std::string& id, journal::SessionState journalled,
                                      std::string* reason = nullptr) const;
    // Joins and forgets the sessions whose thread ended. Unless the daemon is stopping, one
    // that ended outside a final state, or could not record it, is recorded broken (or in its
    // final state) now, or kept in memory until the journal takes it.
    void reap(journal::Journal& journal, bool stopping);
    // Records what reap() kept in memory, as far as the journal takes it now.
    void record_pending(journal::Journal& journal);
    // The journal's file is gone or read-only: every running session pauses with `why`.
    void journal_lost(const std::string& why);
    // Each session's last heartbeat, for the watchdog.
    std::vector<std::pair<std::string, std::chrono::steady_clock::time_point>> heartbeats() const;
    // SIGTERM: every session checkpoints and its thread ends; the registry is empty after.
    void shutdown_all();

  private:
    Live sessions_;
    std::map<std::string, std::pair<journal::SessionState, std::string>> unrecorded_;
};

}  // namespace gyrocal::daemon
