// Issue 24.1: a redone run repeats only what the measurement needs. The prompts confirmed in
// the session and a completed warm-up hold until a fault breaks their premise (the gyro
// powered up again, the table lost its zero); gyrocal-procedure(5) states the rule.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>

#include "gyrocal/runner/runner.hpp"
#include "gyrocal/session/session.hpp"

namespace gyrocal::session {

namespace {

// The journal's step events that recall_premises() reads back after a restart.
constexpr std::string_view kWarmUpDone = "warm-up completed";
constexpr std::string_view kPremiseBroken = "premises broken: ";

}  // namespace

void Session::recall_premises() {
    // A restart of the daemon is not a loss of the instrument's power: what the journal says
    // was confirmed, and a warm-up it says completed, hold until a fault says otherwise.
    const auto events = journal_->events(id());
    if (!events) {
        return;
    }
    for (const auto& e : events.value()) {
        if (e.kind == journal::EventKind::confirm && e.reason.rfind("p", 0) == 0) {
            const auto colon = e.reason.find(": ");
            if (colon != std::string::npos) {
                confirmed_prompts_.push_back(e.reason.substr(colon + 2));
            }
        } else if (e.kind == journal::EventKind::step && e.reason.rfind(kWarmUpDone, 0) == 0) {
            warmed_up_ = true;
        } else if (e.kind == journal::EventKind::step && e.reason.rfind(kPremiseBroken, 0) == 0) {
            confirmed_prompts_.clear();
            warmed_up_ = warmed_up_ && e.reason.find("power") == std::string::npos;
        }
    }
}

void Session::premise_broken(bool power, const std::string& why) {
    if (confirmed_prompts_.empty() && (!power || !warmed_up_)) {
        return;  // nothing held that this breaks
    }
    confirmed_prompts_.clear();
    if (power) {
        warmed_up_ = false;
    }
    premise_why_ = why;
    (void)journal_->append_event(
        id(), journal::EventKind::step,
        std::string{kPremiseBroken} + why +
            (power ? ": the prompts are asked again and the warm-up is repeated"
                   : ": the prompts are asked again"),
        station_now());
}

bool Session::warm_up(const engine::Op& op, double duration_s) {
    warm_up_op_ = static_cast<std::size_t>(&op - config_.plan.ops.data());
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g s", duration_s);
    if (warmed_up_) {
        // 24.1: the instrument stayed powered since its warm-up; only a loss of power undoes it.
        const std::string why =
            std::string{"warm-up skipped: dwell "} + buf +
            " already done in this session and the instrument has not lost power since";
        (void)journal_->append_event(id(), journal::EventKind::step, why, station_now());
        publish("warm_up_skipped", {{"reason", why}, {"station_time_s", station_now()}});
        // A declared deviation, on every output (issue 24 item 6): a run redone without its
        // warm-up takes its readings at other moments of the instrument's life than the
        // interrupted series would have, so its result is a new series, stated as such.
        std::string run = "the run";
        if (op.run < config_.plan.runs.size()) {
            const auto& r = config_.plan.runs[op.run];
            run = "run " + r.key + " (clause " + r.spec_clause + ")";
        }
        char when[32];
        std::snprintf(when, sizeof when, "%.0f", station_now());
        (void)journal_->append_flag(
            id(), analysis::Flag{"warm_up_kept",
                                 "at station time " + std::string{when} + " s: " + run +
                                     " was redone without repeating its warm-up (dwell " + buf +
                                     "): the instrument completed it earlier in this session and "
                                     "kept power; its readings are a new series taken later than "
                                     "planned"});
        return false;
    }
    (void)journal_->append_event(id(), journal::EventKind::step,
                                 std::string{"warm-up: dwell "} + buf, station_now());
    return true;
}

bool Session::prompt(const std::string& text) {
    if (std::find(confirmed_prompts_.begin(), confirmed_prompts_.end(), text) !=
        confirmed_prompts_.end()) {
        // 24.1: confirmed earlier in this session and nothing since says its premise broke
        // (no power-up or warm-up of the gyro, no loss of the table's zero): not asked again.
        // Journalled as a confirm the operator gave before (the journal's kinds); the live
        // event is prompt_skipped.
        const std::string why =
            "skipped: already confirmed in this session, and no fault "
            "since broke its premise: " +
            text;
        (void)journal_->append_event(id(), journal::EventKind::confirm, why, station_now());
        publish("prompt_skipped",
                {{"text", text}, {"reason", why}, {"station_time_s", station_now()}});
        return true;
    }
    std::string pid;
    {
        const std::lock_guard lock(mutex_);
        pid = "p" + std::to_string(++prompts_);
        prompt_ = PendingPrompt{pid, text};
        confirmed_ = false;
    }
    // The state first: a subscriber that drops its prompt on any state but running (alerts)
    // must meet the prompt after it.
    publish("state", {{"state", "waiting"}, {"reason", pid + ": " + text}});
    event(journal::EventKind::prompt, pid + ": " + text);
    publish("prompt", {{"prompt_id", pid}, {"text", text}});
    // An immediate pause and the suspenders hold while the operator is awaited too: the prompt
    // is withdrawn, and asked again when its run is redone.
    std::unique_lock lock(mutex_);
    while (!confirmed_ && !abort_ && !shutdown_ && !pause_immediate_ && !suspend_) {
        cv_.wait_for(lock, std::chrono::seconds(1));
        lock.unlock();
        beat();
        poll_laboratory(false);
        lock.lock();
    }
    const bool ok = confirmed_;
    prompt_.reset();
    confirmed_ = false;
    lock.unlock();
    if (ok) {
        event(journal::EventKind::confirm, pid + ": " + text);
        confirmed_prompts_.push_back(text);
    }
    if (state() == journal::SessionState::running) {
        publish("state", {{"state", "running"}, {"reason", ""}});
    }
    return ok;
}

void Session::note_warm_up_progress(std::size_t op) {
    if (warm_up_op_ && op > *warm_up_op_) {
        // The op after the warm-up has begun: the warm-up is done (or was skipped).
        if (!warmed_up_) {
            warmed_up_ = true;
            (void)journal_->append_event(id(), journal::EventKind::step, std::string{kWarmUpDone},
                                         station_now());
        }
        warm_up_op_.reset();
    }
}

}  // namespace gyrocal::session
