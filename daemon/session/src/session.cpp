#include "gyrocal/session/session.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/runner/device_lifecycle.hpp"
#include "gyrocal/runner/runner.hpp"
#include "gyrocal/session/device_stats.hpp"
#include "gyrocal/session/outputs.hpp"
#include "gyrocal/session/record_outputs.hpp"

namespace gyrocal::session {

namespace {

constexpr std::size_t kLastReadings = 5;
constexpr auto kProgressEvery = std::chrono::milliseconds(200);

// A journal that cannot write (a full disk, a lock held too long) is not a device link: the
// session must pause with the reason, not wait for a link that never broke.
Error journal_fault(const Error& e) {
    // The journal's messages begin "journal <path>: "; a code in front would only repeat it.
    return make_error(Errc::fault,
                      e.message.rfind("journal", 0) == 0 ? e.message : "journal: " + e.message);
}

Json opt(const std::optional<double>& v) {
    return v ? Json(*v) : Json(nullptr);
}

}  // namespace

station::Station snapshot_station(const journal::SessionRecord& record,
                                  const drivers::PluginRegistry* plugins) {
    return station::parse_station(record.station_snapshot, record.station_file, plugins);
}

Session::Session(SessionConfig config, EventFn on_event)
    : config_(std::move(config)), on_event_(std::move(on_event)), suspenders_(config_.suspenders) {
    state_ = config_.record.state == journal::SessionState::created ? journal::SessionState::running
                                                                    : config_.record.state;
    reason_ = config_.record.state_reason;
    beat();
}

Session::~Session() {
    shutdown();
    join();
}

void Session::start() {
    thread_ = std::thread([this] { main(); });
}

void Session::join() {
    if (thread_.joinable()) {
        thread_.join();
    }
}

void Session::beat() {
    heartbeat_ns_.store(std::chrono::steady_clock::now().time_since_epoch().count());
}

std::chrono::steady_clock::time_point Session::heartbeat() const {
    return std::chrono::steady_clock::time_point{
        std::chrono::steady_clock::duration{heartbeat_ns_.load()}};
}

std::string Session::reason() const {
    const std::lock_guard lock(mutex_);
    return reason_;
}

bool Session::state_recorded() const {
    const std::lock_guard lock(mutex_);
    return state_recorded_;
}

std::string Session::shown_state() const {
    const std::lock_guard lock(mutex_);
    return prompt_ && state_ == journal::SessionState::running
               ? std::string{"waiting"}
               : std::string{journal::to_string(state_)};
}

journal::SessionState Session::state() const {
    const std::lock_guard lock(mutex_);
    return state_;
}

double Session::station_now() const {
    return clock_ ? seconds_between(Clock::time_point{}, clock_->now()) : 0.0;
}

// ---- commands (control thread) ----

std::optional<Refusal> Session::pause(bool immediate) {
    const std::lock_guard lock(mutex_);
    if (state_ != journal::SessionState::running) {
        return Refusal{
            Refusal::Kind::invalid_state,
            "session " + id() + " is " + std::string{journal::to_string(state_)} + ", not running"};
    }
    (immediate ? pause_immediate_ : pause_deferred_) = true;
    cv_.notify_all();
    return std::nullopt;
}

std::optional<Refusal> Session::resume() {
    const std::lock_guard lock(mutex_);
    if (state_ != journal::SessionState::paused) {
        return Refusal{Refusal::Kind::invalid_state,
                       "session " + id() + " is " + std::string{journal::to_string(state_)} +
                           ", not paused" +
                           (state_ == journal::SessionState::suspended
                                ? " (a suspended session resumes by itself once its conditions "
                                  "hold)"
                                : "")};
    }
    resume_ = true;
    cv_.notify_all();
    return std::nullopt;
}

std::optional<Refusal> Session::abort(const std::string& by) {
    const std::lock_guard lock(mutex_);
    if (journal::is_final(state_) || done_) {
        return Refusal{Refusal::Kind::invalid_state,
                       "session " + id() + " is " + std::string{journal::to_string(state_)}};
    }
    abort_ = true;
    abort_by_ = by;
    cv_.notify_all();
    return std::nullopt;
}

std::optional<Refusal> Session::confirm(const std::optional<std::string>& prompt_id) {
    const std::lock_guard lock(mutex_);
    if (!prompt_) {
        return Refusal{Refusal::Kind::invalid_state, "session " + id() + " has no pending prompt"};
    }
    if (prompt_id && *prompt_id != prompt_->id) {
        return Refusal{Refusal::Kind::not_found, "session " + id() + " has no prompt '" +
                                                     *prompt_id + "' (pending: '" + prompt_->id +
                                                     "')"};
    }
    confirmed_ = true;
    cv_.notify_all();
    return std::nullopt;
}

void Session::shutdown() {
    const std::lock_guard lock(mutex_);
    shutdown_ = true;
    cv_.notify_all();
}

void Session::journal_lost(const std::string& why) {
    const std::lock_guard lock(mutex_);
    if (state_ == journal::SessionState::running) {
        fault_ = why;
        cv_.notify_all();
    }
}

Json Session::status() const {
    const std::lock_guard lock(mutex_);
    const auto& r = config_.record;
    Json j;
    j["id"] = r.id;
    j["station"] = config_.station;
    j["procedure"] = r.procedure_file;
    // Issue 24.3: a running session whose runner waits for the operator is `waiting`, its own
    // state in status, list, the API and the metrics (never journalled: the journal keeps
    // `running`, and a restart asks the prompt again).
    j["state"] = prompt_ && state_ == journal::SessionState::running
                     ? std::string{"waiting"}
                     : std::string{journal::to_string(state_)};
    j["reason"] = reason_;
    j["operator"] = r.operator_name;
    j["instrument"] = {{"model", r.instrument_model}, {"serial", r.instrument_serial}};
    j["unattended"] = r.unattended;
    j["step"] = step_;
    j["run"] = {{"index", run_ ? Json(*run_) : Json(nullptr)},
                {"key", run_ ? Json(config_.plan.runs[*run_].key) : Json(nullptr)},
                {"count", config_.plan.runs.size()}};
    j["progress_pct"] = percent_;
    j["eta_s"] = eta_s_;
    j["elapsed_s"] = elapsed_s_;
    j["readings"] = {{"committed", committed_}, {"total", config_.plan.readings}};
    j["last_readings"] = Json::array();
    for (const auto& x : last_readings_) {
        j["last_readings"].push_back(x);
    }
    // One field agrees with the state: suspended is true exactly when the state is.
    j["suspended"] = state_ == journal::SessionState::suspended;
    j["suspenders"] = Json::array();
    for (const auto& x : suspended_by_) {
        const auto& t = x.tripped;
        j["suspenders"].push_back({{"condition", to_string(t.condition)},
                                   {"reason", t.reason + (x.cleared ? " (cleared, settling)" : "")},
                                   {"since_s", t.since_s},
                                   {"cleared", x.cleared}});
    }
    j["prompt"] = prompt_ ? Json{{"id", prompt_->id}, {"text", prompt_->text}} : Json(nullptr);
    j["pause_requested"] = pause_deferred_ || pause_immediate_;
    j["devices"] = device_status_;
    j["environment"] = environment_;
    return j;
}

// ---- the session's thread ----

void Session::publish(const std::string& kind, const Json& fields) {
    if (on_event_) {
        on_event_(id(), kind, fields);
    }
}

void Session::event(journal::EventKind kind, const std::string& reason) {
    const double t = station_now();
    auto e = journal_->append_event(id(), kind, reason, t);
    Json fields{{"reason", reason}, {"station_time_s", t}};
    if (e) {
        fields["seq"] = e.value().seq;
    }
    publish(std::string{journal::to_string(kind)}, fields);
}

void Session::mark_broken(const std::string& why) {
    const bool recorded = journal_ && journal_->mark_broken(id(), why).ok();
    {
        const std::lock_guard lock(mutex_);
        state_ = journal::SessionState::broken;
        reason_ = why;
        state_recorded_ = recorded;
    }
    publish("broken", {{"reason", why}, {"station_time_s", station_now()}});
    publish("state", {{"state", "broken"}, {"reason", why}});
}

void Session::set_state(journal::SessionState s, const std::string& reason) {
    {
        const std::lock_guard lock(mutex_);
        state_ = s;
        reason_ = reason;
    }
    const bool recorded = journal_->set_state(id(), s, reason).ok();
    {
        const std::lock_guard lock(mutex_);
        state_recorded_ = recorded;
    }
    publish("state", {{"state", journal::to_string(s)}, {"reason", reason}});
}

Session::Stop Session::pending_stop() const {
    const std::lock_guard lock(mutex_);
    if (shutdown_) {
        return Stop::shutdown;
    }
    if (abort_) {
        return Stop::abort;
    }
    if (fault_) {
        return Stop::fault;
    }
    if (suspend_) {
        return Stop::suspend;
    }
    if (pause_immediate_ || boundary_pause_) {
        return Stop::pause;
    }
    return Stop::none;
}

void Session::main() {
    try {
        body();
    } catch (const std::exception& e) {
        // Nothing may leave the thread.
        if (journal_) {
            (void)journal_->append_event(id(), journal::EventKind::fault,
                                         std::string{"internal error: "} + e.what());
        }
        if (devices_.turntable) {
            (void)devices_.turntable->stop();  // whatever went wrong, the table stops
        }
        const std::lock_guard lock(mutex_);
        reason_ = std::string{"internal error: "} + e.what();
    }
    bool stopping = false;
    std::string why;
    {
        const std::lock_guard lock(mutex_);
        stopping = shutdown_;
        why = reason_;
    }
    // Ended, but not by a shutdown (which leaves the session for the next daemon) and not in
    // a final state: it cannot go on, so it is broken with its reason, never left running.
    if (!stopping && !journal::is_final(state()) && journal_) {
        mark_broken("the session could not go on: " +
                    (why.empty() ? std::string{"its thread ended"} : why));
    }
    runner::let_go(devices_.all());
    done_ = true;
    publish("state", {{"state", journal::to_string(state())}, {"reason", "session thread ended"}});
}

void Session::body() {
    auto j = journal::Journal::open(config_.journal);
    if (!j) {
        const std::lock_guard lock(mutex_);
        reason_ = "cannot open the journal: " + j.error().describe();
        return;
    }
    journal_ = std::make_unique<journal::Journal>(std::move(j.value()));
    if (!load_devices()) {
        return;
    }
    // A run left started (a crash, an interrupt) is redone whole: its readings go.
    if (auto keys = journal_->uncommitted_run_keys(id())) {
        for (const auto& k : keys.value()) {
            (void)journal_->discard_uncommitted_run(id(), k);
        }
    }
    if (auto n = journal_->readings(id())) {
        const std::lock_guard lock(mutex_);
        committed_ = n.value().size();
    }
    recall_premises();
    if (config_.resumed) {
        const auto first = journal_->first_unfinished_run_index(id(), plan_run_keys());
        const std::size_t r = first && first.value() ? *first.value() : config_.plan.runs.size();
        event(journal::EventKind::resume,
              "the daemon restarted: resuming at run " + std::to_string(r + 1) + " of " +
                  std::to_string(config_.plan.runs.size()) +
                  (state() == journal::SessionState::paused ? " once resumed" : ""));
    }
    if (state() == journal::SessionState::suspended) {
        set_state(journal::SessionState::running, "resuming after a restart");
    }
    loop();
}

bool Session::load_devices() {
    try {
        if (config_.snapshot.simulated) {
            // A simulated station runs in virtual time from 0 in every daemon, so a resumed
            // session's laboratory is where the journal says it was (runner::StartAt).
            auto v = std::make_unique<VirtualClock>();
            v->set_pace(config_.sim_pace);
            clock_ = std::move(v);
        } else {
            clock_ = std::make_unique<RealClock>();
        }
        devices_ =
            station::make_devices(config_.snapshot, *config_.registry, *clock_, config_.device_log);
        stats_base_.clear();
        (void)take_device_stats("");
        return true;
    } catch (const InputError& e) {
        mark_broken("the station's devices cannot be made: " + e.summary());
        return false;
    }
}

std::vector<journal::RunDeviceStats> Session::take_device_stats(const std::string& run_key) {
    const auto roles = station_roles(devices_);
    stats_base_.resize(roles.size());
    std::vector<journal::RunDeviceStats> runs;
    for (std::size_t i = 0; i < roles.size(); ++i) {
        const drivers::DeviceStats now = roles[i].device->stats();
        runs.push_back(
            {run_key, roles[i].role, roles[i].device->name(), stats_since(now, stats_base_[i])});
        stats_base_[i] = now;
    }
    refresh_device_status();
    return runs;
}

void Session::refresh_device_status() {
    Json shown = Json::array();
    for (const auto& r : station_roles(devices_)) {
        Json d{{"role", r.role},
               {"device", r.device->name()},
               {"state", std::string{drivers::to_string(r.device->state())}}};
        d.update(stats_json(r.device->stats(), true));
        shown.push_back(std::move(d));
    }
    const std::lock_guard lock(mutex_);
    device_status_ = std::move(shown);
}

bool Session::interrupt_check() {
    beat();
    poll_laboratory(false);
    return pending_stop() != Stop::none;
}

void Session::poll_laboratory(bool force) {
    if (!devices_.environment) {
        return;
    }
    const double now = station_now();
    if (!force && last_poll_s_ && now - *last_poll_s_ < config_.suspenders.poll_s) {
        return;
    }
    last_poll_s_ = now;
    const auto e = devices_.environment->read();
    std::vector<Tripped> tripped;
    if (!e) {
        const bool was_down = suspenders_.link_down();
        suspenders_.link_lost(now, devices_.environment->name() + ": " + e.error().describe());
        if (!was_down) {
            tripped.push_back(suspenders_.active().back());
        }
    } else {
        tripped = suspenders_.observe(now, e.value().temperature_c, e.value().humidity_pct);
    }
    show_suspenders();
    const std::lock_guard lock(mutex_);
    if (e) {
        environment_ = {{"temperature_c", e.value().temperature_c},
                        {"humidity_pct", e.value().humidity_pct},
                        {"t_s", now}};
    }
    if (!tripped.empty()) {
        suspend_ = true;
    }
}

void Session::forget_discarded(const std::vector<std::string>& run_keys) {
    // The status counts what the journal holds: without this, a pause, suspension or fault
    // inside a run left its discarded readings counted (and shown) until the daemon restarted,
    // and the redone run counted them twice.
    const auto stored = journal_->readings(id());
    const std::lock_guard lock(mutex_);
    if (stored) {
        committed_ = stored.value().size();
    }
    std::erase_if(last_readings_, [&](const Json& r) {
        return std::find(run_keys.begin(), run_keys.end(), r["run_key"].get<std::string>()) !=
               run_keys.end();
    });
}

bool Session::nap(double s) {
    // In slices of at most a second (station time on a virtual clock, which must pass for a
    // simulated laboratory to change; real time otherwise), so a stop is seen within one.
    const auto must_end = [&] { return shutdown_ || abort_; };
    double left = s;
    while (left > 0.0) {
        beat();
        const double slice = std::min(left, 1.0);
        if (clock_->is_virtual()) {
            clock_->sleep_for(std::chrono::duration_cast<Clock::duration>(Seconds{slice}));
            const std::lock_guard lock(mutex_);
            if (must_end()) {
                return false;
            }
        } else {
            std::unique_lock lock(mutex_);
            if (cv_.wait_for(lock, std::chrono::duration<double>(slice), must_end)) {
                return false;
            }
        }
        left -= slice;
    }
    return true;
}

bool Session::wait_paused() {
    std::unique_lock lock(mutex_);
    while (!resume_ && !abort_ && !shutdown_) {
        cv_.wait_for(lock, std::chrono::seconds(1));
        beat();
    }
    const bool resumed = resume_ && !abort_ && !shutdown_;
    resume_ = false;
    lock.unlock();
    if (resumed) {
        // A fault the operator has cleared at the table is cleared in the drive too.
        if (devices_.turntable) {
            (void)devices_.turntable->clear_fault();
        }
        event(journal::EventKind::resume, "resumed by the operator");
        set_state(journal::SessionState::running, "");
    }
    return resumed;
}

// ---- the loop and its handlers (one per event of the runner or of the session) ----

void Session::loop() {
    while (true) {
        if (state() == journal::SessionState::paused) {
            (void)wait_paused();
        }
        if (pending_stop() == Stop::shutdown) {
            break;
        }
        if (pending_stop() == Stop::abort) {
            on_abort();
            return;
        }
        const auto first = journal_->first_unfinished_run_index(id(), plan_run_keys());
        if (!first) {
            mark_broken("journal: " + first.error().describe());
            return;
        }
        if (!first.value()) {
            finish();
            return;
        }
        const std::size_t r = *first.value();
        runner::Runner runner(config_.plan, config_.snapshot.limits, devices_, *clock_);
        runner.on_interrupt_check([this] { return interrupt_check(); });
        runner.on_prompt([this](const std::string& text) { return prompt(text); });
        runner.on_warm_up(
            [this](const engine::Op& op, double duration_s) { return warm_up(op, duration_s); });
        runner.on_run_start([this](const engine::Run& run) { return on_run_start(run); });
        runner.on_run_end([this](const engine::Run& run, std::span<const analysis::Flag> flags) {
            return on_run_end(run, flags);
        });
        runner.on_flag([this](const analysis::Flag& f) { on_flag(f); });
        runner.on_reading([this](const runner::ReadingRecord& rec) { return on_reading(rec); });
        runner.on_static_chunk([this](const runner::StaticChunk& c) { return on_static_chunk(c); });
        runner.on_static_resume(
            [this](std::size_t run, std::size_t record) { return on_static_resume(run, record); });
        runner.on_progress([this](const runner::Progress& p) { on_progress(p); });
        // Flags raised between runs are kept with the next run's commit: a redone run replays
        // the checks before it, and must not journal their findings twice.
        between_flags_.clear();
        const auto result = runner.run(start_at(r));
        if (result) {
            continue;  // every run committed: finish() on the next turn
        }
        if (!on_runner_stopped(r, result.error())) {
            return;
        }
    }
}

std::vector<std::string> Session::plan_run_keys() const {
    std::vector<std::string> keys;
    for (const auto& r : config_.plan.runs) {
        keys.push_back(r.key);
    }
    return keys;
}

runner::StartAt Session::start_at(std::size_t r) {
    runner::StartAt from{r, std::nullopt};
    if (r > 0) {
        // The station time the previous run ended at (a virtual clock is moved there).
        if (auto runs = journal_->committed_runs(id())) {
            for (const auto& rec : runs.value()) {
                if (rec.run_key == config_.plan.runs[r - 1].key && rec.end_station_time_s) {
                    from.station_time =
                        Clock::time_point{} + std::chrono::duration_cast<Clock::duration>(
                                                  Seconds{*rec.end_station_time_s});
                }
            }
        }
    }
    return from;
}

void Session::on_abort() {
    std::string by;
    {
        const std::lock_guard lock(mutex_);
        by = abort_by_;
    }
    set_state(journal::SessionState::aborted, "aborted by " + by);
    event(journal::EventKind::abort, "aborted by " + by);
}

Result<void> Session::on_run_start(const engine::Run& run) {
    {
        const std::lock_guard lock(mutex_);
        if (pause_deferred_) {
            boundary_pause_ = true;  // the boundary: pause here
        }
    }
    if (pending_stop() != Stop::none) {
        return make_error(Errc::interrupted, "interrupted at a run boundary");
    }
    if (auto d = journal_->discard_uncommitted_run(id(), run.key); !d) {
        return journal_fault(d.error());
    } else if (d.value() > 0) {
        // Issue 30 item 11: a run cut by a journal fault (a full disk) and redone now must not
        // count its discarded readings twice (status said committed 250 of 249).
        forget_discarded({run.key});
    }
    if (auto b = journal_->begin_run(id(), run.key, static_cast<std::int64_t>(run.index)); !b) {
        return journal_fault(b.error());
    }
    {
        const std::lock_guard lock(mutex_);
        run_ = run.index;
    }
    (void)journal_->append_event(id(), journal::EventKind::step,
                                 "run " + std::to_string(run.index + 1) + "/" +
                                     std::to_string(config_.plan.runs.size()) + " " + run.key,
                                 station_now());
    return {};
}

Result<void> Session::on_run_end(const engine::Run& run, std::span<const analysis::Flag> flags) {
    std::vector<analysis::Flag> all = between_flags_;
    all.insert(all.end(), flags.begin(), flags.end());
    const auto stats = take_device_stats(run.key);
    if (auto c = journal_->commit_run(id(), run.key, station_now(), all, stats); !c) {
        return journal_fault(c.error());
    }
    between_flags_.clear();
    return {};
}

void Session::on_flag(const analysis::Flag& flag) {
    if (flag.code == "gyro_warmup") {
        premise_broken(true, "the gyro reported a warm-up (it was powered up again)");
    }
    between_flags_.push_back(flag);
}

Result<void> Session::on_reading(const runner::ReadingRecord& rec) {
    journal::JournalReading jr;
    jr.run_key = config_.plan.runs[rec.run].key;
    jr.reading_index = static_cast<std::int64_t>(rec.index);
    jr.trigger_id = rec.trigger_id;
    jr.station_time_s = rec.station_time_s;
    jr.reading = rec.reading;
    jr.temperature_c = rec.temperature_c;
    jr.humidity_pct = rec.humidity_pct;
    if (auto c = journal_->commit_reading(id(), jr); !c) {
        return journal_fault(c.error());
    }
    if (std::find(rec.reading.flags.begin(), rec.reading.flags.end(), "gyro_warmup") !=
        rec.reading.flags.end()) {
        premise_broken(true, "the gyro reported a warm-up (it was powered up again)");
    }
    const auto& x = rec.reading;
    Json fields{
        {"index", rec.index}, {"run_key", jr.run_key},       {"item", analysis::to_string(x.item)},
        {"t_s", opt(x.t_s)},  {"gyro_deg", opt(x.gyro_deg)}, {"table_deg", opt(x.table_deg)}};
    refresh_device_status();
    {
        const std::lock_guard lock(mutex_);
        ++committed_;
        last_readings_.push_back(fields);
        if (last_readings_.size() > kLastReadings) {
            last_readings_.pop_front();
        }
    }
    publish("reading", fields);
    return {};
}

void Session::on_progress(const runner::Progress& p) {
    note_warm_up_progress(p.op);
    const auto now = std::chrono::steady_clock::now();
    Json fields;
    bool send = false;
    {
        const std::lock_guard lock(mutex_);
        step_ = p.step;
        percent_ = p.percent;
        eta_s_ = p.eta_s;
        elapsed_s_ = station_now();
        if (now - last_progress_event_ >= kProgressEvery || p.op == p.ops) {
            last_progress_event_ = now;
            send = true;
            fields = {{"percent", p.percent},
                      {"eta_s", p.eta_s},
                      {"elapsed_s", elapsed_s_},
                      {"run", run_ ? Json(*run_) : Json(nullptr)},
                      {"runs", p.runs},
                      {"readings", committed_},
                      {"readings_total", p.readings_total},
                      {"step", p.step}};
        }
    }
    if (send) {
        publish("progress", fields);
    }
}

bool Session::on_runner_stopped(std::size_t from_run, const Error& error) {
    // The interrupted run is redone: its readings go now.
    if (auto k = journal_->uncommitted_run_keys(id())) {
        for (const auto& key : k.value()) {
            (void)journal_->discard_uncommitted_run(id(), key);
        }
        forget_discarded(k.value());
    }
    // The run to do next: the first unfinished one now, not `from_run`, where this runner
    // started (it went on through the runs after it).
    std::size_t next = from_run;
    if (const auto f = journal_->first_unfinished_run_index(id(), plan_run_keys());
        f && f.value()) {
        next = *f.value();
    }
    const std::string at =
        "run " + std::to_string(next + 1) + "/" + std::to_string(config_.plan.runs.size());
    switch (pending_stop()) {
        case Stop::shutdown:
            on_shutdown_checkpoint();
            return false;
        case Stop::abort:
            return true;  // recorded at the top of the loop
        case Stop::fault:
            on_journal_fault(at);
            return true;
        case Stop::pause:
            on_operator_pause();
            return true;
        case Stop::suspend:
        case Stop::none:
            break;
    }
    bool suspend = false;
    {
        const std::lock_guard lock(mutex_);
        suspend = suspend_;
        suspend_ = false;
    }
    if (!suspend && error.code != Errc::interrupted && runner::is_link_error(error.code)) {
        suspenders_.link_lost(station_now(), error.describe());
        suspend = true;
        show_suspenders();
    }
    if (suspend && !suspenders_.any_active()) {
        // Asked for by a condition that has cleared since (a drift seen while the last
        // suspension settled): nothing fails, so no suspension and never one without a
        // reason (issue 24.2); the interrupted run is redone at once.
        if (config_.device_log) {
            config_.device_log->info(
                "session {}: a suspension asked for with nothing failing "
                "is dropped; {} is redone",
                id(), at);
        }
        return true;
    }
    if (suspend) {
        on_suspension(at);
    } else {
        on_run_fault(error);
    }
    return true;
}

void Session::on_shutdown_checkpoint() {
    event(journal::EventKind::pause,
          "checkpoint: the daemon is stopping; the table is stopped and the session resumes at "
          "its first unfinished run when the daemon starts again");
}

void Session::on_journal_fault(const std::string& at) {
    std::string why;
    {
        const std::lock_guard lock(mutex_);
        why = fault_.value_or("");
        fault_.reset();
        pause_deferred_ = pause_immediate_ = boundary_pause_ = false;
    }
    event(journal::EventKind::fault, why);
    set_state(journal::SessionState::paused,
              "fault: " + why + " (clear the cause, then resume; " + at + " is redone)");
}

void Session::on_operator_pause() {
    bool deferred = false;
    {
        // An immediate pause wins over a deferred one asked for before it: the run was cut,
        // and the message must say so.
        const std::lock_guard lock(mutex_);
        deferred = boundary_pause_ && !pause_immediate_;
        pause_deferred_ = pause_immediate_ = boundary_pause_ = false;
        resume_ = false;
    }
    const std::string why = deferred ? "paused by the operator at a run boundary"
                                     : "paused by the operator (immediate): the table is stopped "
                                       "and the interrupted run is redone";
    event(journal::EventKind::pause, why);
    set_state(journal::SessionState::paused, why);
}

void Session::on_suspension(const std::string& at) {
    std::string why;
    for (const auto& t : suspenders_.active()) {
        why += (why.empty() ? "" : "; ") + std::string{to_string(t.condition)} + ": " + t.reason;
    }
    why += " (" + at + " is redone)";
    event(journal::EventKind::suspend, why);
    // A declared deviation of the session (issue 24 item 6, found by the night rehearsal): the
    // results and the certificate state each suspension, what held it and the run redone,
    // not only the journal's events. Journalled now, so a restart keeps it.
    char when[32];
    std::snprintf(when, sizeof when, "%.0f", station_now());
    (void)journal_->append_flag(
        id(), analysis::Flag{"suspended", "at station time " + std::string{when} + " s: " + why});
    set_state(journal::SessionState::suspended, why);
    if (!wait_suspended()) {
        return;  // shutdown or abort: handled at the top of the loop
    }
    const bool by_link = std::any_of(suspended_by_.begin(), suspended_by_.end(), [](const auto& x) {
        return x.tripped.condition == Condition::link;
    });
    const bool by_lab = std::any_of(suspended_by_.begin(), suspended_by_.end(), [](const auto& x) {
        return x.tripped.condition != Condition::link;
    });
    std::string held;
    if (by_lab) {
        held = "conditions held for " +
               std::to_string(static_cast<int>(config_.suspenders.settle_s)) + " s";
    }
    if (by_link) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "%sthe link is back and its devices answer (held %g s)",
                      held.empty() ? "" : "; ", config_.suspenders.link_settle_s);
        held += buf;
    }
    {
        // A request to suspend raised while this one settled (a drift seen on the way) is
        // this suspension's: left set, it suspended again 20 ms after the resume with an
        // empty reason (issue 24.2).
        const std::lock_guard lock(mutex_);
        suspend_ = false;
        suspended_by_.clear();
    }
    event(journal::EventKind::resume, held + ": resuming at " + at);
    set_state(journal::SessionState::running, "");
}

void Session::on_run_fault(const Error& error) {
    // A fault, or a prompt nobody answered: the table is stopped (runner); the operator clears
    // the cause and resumes. The error's own words; describe() would prefix its code ("fault:
    // journal: …"), and the state's reason says "fault: " already.
    const std::string why = error.message.empty() ? error.describe() : error.message;
    {
        // The operator's resume after clearing the fault must not meet an old pause.
        const std::lock_guard lock(mutex_);
        pause_deferred_ = pause_immediate_ = boundary_pause_ = false;
    }
    refresh_device_status();  // the faulted device's state and last error
    if (devices_.turntable) {
        // A table that faulted or was e-stopped may have lost its zero: what the operator
        // confirmed about the mount is asked again (24.1). The instrument kept its power.
        if (const auto st = devices_.turntable->status();
            st && (st.value().fault || st.value().estop)) {
            premise_broken(false, "the table faulted or was e-stopped: its zero may be lost");
        }
    }
    event(journal::EventKind::fault, why);
    set_state(journal::SessionState::paused, "fault: " + why + " (clear the cause, then resume)");
}

void Session::finish() {
    for (const auto& f : between_flags_) {  // those after the last run
        (void)journal_->append_flag(id(), f);
    }
    between_flags_.clear();
    auto stored = journal_->readings(id());
    auto flags = journal_->flags(id());
    if (!stored || !flags) {
        mark_broken("journal: " + (!stored ? stored.error() : flags.error()).describe());
        return;
    }
    // The journal's snapshots, as the session began: an edit of the files since changes
    // neither the Type B inputs nor the hashes the results record.
    RecordContext in;
    in.record = &config_.record;
    in.plan = &config_.plan;
    in.station = &config_.snapshot;
    in.readings = std::move(stored).value();
    in.flags = flags.value();
    if (auto chunks = journal_->static_chunks(id())) {
        in.static_chunks = std::move(chunks).value();
    }
    in.virtual_clock = clock_->is_virtual();
    in.station_time_s = station_now();
    const std::size_t readings = in.readings.size();
    try {
        auto out = outputs_from_record(in);
        if (!out) {
            mark_broken("cannot make the outputs: " + out.error().describe());
            return;
        }
        if (auto sr = journal_->store_results(id(), out.value().results_json); !sr) {
            mark_broken("cannot store the results: " + sr.error().describe());
            return;
        }
        if (auto c = journal_->store_certificate(id(), out.value().certificate_pdf,
                                                 out.value().certificate_xml);
            !c) {
            mark_broken("cannot store the certificate: " + c.error().describe());
            return;
        }
    } catch (const InputError& e) {
        mark_broken("cannot analyse the readings: " + e.summary());
        return;
    }
    // An abort acknowledged while the results were being made is honoured, not dropped: the
    // state is decided under the lock that abort() takes, so abort either sees a final state
    // (and is refused) or wins here. The results stay stored either way.
    std::optional<std::string> aborted_by;
    {
        const std::lock_guard lock(mutex_);
        if (abort_) {
            aborted_by = abort_by_;
        }
        state_ = aborted_by ? journal::SessionState::aborted : journal::SessionState::finished;
    }
    if (aborted_by) {
        const std::string why = "aborted by " + *aborted_by +
                                " after its last reading (the results and certificate are stored)";
        event(journal::EventKind::abort, why);
        set_state(journal::SessionState::aborted, why);
        return;
    }
    event(journal::EventKind::finish,
          std::to_string(readings) + " readings; results and certificate stored");
    set_state(journal::SessionState::finished, "");
}

}  // namespace gyrocal::session
