#pragma once
// One calibration session as the daemon runs it, on a thread of its own: the procedure's
// runs executed by runner::Runner against the station's devices, every reading committed to
// the journal before the runner moves on, and the session's life around it (DESIGN
// "Sessions, persistence, resume"):
//   - resume: the first unfinished run (journal), after a pause, a suspension or a restart;
//   - pause: deferred to the next run boundary, or immediate (the table stops, the
//     interrupted run is redone);
//   - suspenders (suspenders.hpp) on the laboratory and on every device link;
//   - operator prompts, answered by confirm();
//   - faults: the table stops and the session pauses with the reason;
//   - shutdown (SIGTERM): the table stops, a checkpoint is recorded, the thread ends; the
//     session stays unfinished so the next daemon resumes it.
//
// Threads: the session's own runs everything with the devices and its own journal
// connection; the control thread calls the commands and status(), which only take the lock.

#include <spdlog/fwd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/api/station_devices.hpp"
#include "gyrocal/engine/plan.hpp"
#include "gyrocal/journal/journal.hpp"
#include "gyrocal/session/suspenders.hpp"
#include "gyrocal/station/station.hpp"

namespace gyrocal::runner {
struct StartAt;
struct ReadingRecord;
struct Progress;
struct StaticChunk;
struct StaticResume;
}  // namespace gyrocal::runner

namespace gyrocal::session {

using Json = nlohmann::ordered_json;

struct SessionConfig {
    std::filesystem::path journal;
    const drivers::PluginRegistry* registry = nullptr;
    std::string station;  // the station's name
    // The station as the journal snapshotted it (snapshot_station(record)): the session's
    // devices, limits and analysis inputs, and the hash its results record. Never the file,
    // which may have been edited since the session began.
    station::Station snapshot;
    // The log the station's devices are lent (drivers::HostContext::log); null: nowhere.
    std::shared_ptr<spdlog::logger> device_log;
    engine::Plan plan;
    journal::SessionRecord record;  // as journalled (state: where the session was)
    SuspenderLimits suspenders;
    double sim_pace = 0.0;  // simulated stations: station seconds per real second (0: no wait)
    bool resumed = false;   // found unfinished when the daemon started
};

// The station a session runs on, parsed from its record's station_snapshot (under the name
// station_file) and checked whole; with `plugins` its devices are made and let go, as at
// `start`. Throws InputError with every problem.
station::Station snapshot_station(const journal::SessionRecord& record,
                                  const drivers::PluginRegistry* plugins);

// Why a command was refused; the control API's error codes of the same names.
struct Refusal {
    enum class Kind { invalid_state, not_found };
    Kind kind;
    std::string message;
};

class Session {
  public:
    // kind: a journal event kind or "progress", "reading", "state"; called on the session's
    // thread, so it must only hand the event on.
    using EventFn = std::function<void(const std::string& session, const std::string& kind,
                                       const Json& fields)>;

    Session(SessionConfig config, EventFn on_event);
    ~Session();  // shuts down and joins
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    void start();
    const std::string& id() const { return config_.record.id; }
    const std::string& station() const { return config_.station; }
    const std::string& operator_name() const { return config_.record.operator_name; }

    std::optional<Refusal> pause(bool immediate);
    std::optional<Refusal> resume();
    std::optional<Refusal> abort(const std::string& by);
    std::optional<Refusal> confirm(const std::optional<std::string>& prompt_id);
    // SIGTERM: stop the table, checkpoint, end the thread (the session stays resumable).
    void shutdown();
    // The daemon found the journal deleted, replaced or read-only: a fault at once (the table
    // stops, the session pauses with `why`), not at the next commit, which may be an hour away.
    void journal_lost(const std::string& why);
    void join();

    journal::SessionState state() const;
    std::string reason() const;  // why it is in its state
    // The state as status() shows it: state(), or `waiting` while a prompt waits for the
    // operator in a running session (never journalled; issue 24.3).
    std::string shown_state() const;
    bool done() const { return done_.load(); }  // the thread has ended
    // The journal holds the state() the session is in (false after a write that failed, e.g.
    // on a full disk or a deleted journal: the daemon then records it when it can).
    bool state_recorded() const;
    Json status() const;
    // Last sign of life of the session's thread (for the watchdog).
    std::chrono::steady_clock::time_point heartbeat() const;

  private:
    enum class Stop { none, shutdown, abort, fault, pause, suspend };

    void main();
    void body();
    bool load_devices();
    // The run loop: one runner per stretch of runs, until the plan is done or the thread
    // must end; each event of the runner, and each way a runner stops, has its handler.
    void loop();
    std::vector<std::string> plan_run_keys() const;
    // Where a runner starting at run `r` begins: the run, and the station time the run before
    // it ended at.
    runner::StartAt start_at(std::size_t r);
    void on_abort();
    // The runner's hooks (runner::Runner::on_*), on the session's thread.
    Result<void> on_run_start(const engine::Run& run);
    Result<void> on_run_end(const engine::Run& run, std::span<const analysis::Flag> flags);
    void on_flag(const analysis::Flag& flag);
    Result<void> on_reading(const runner::ReadingRecord& rec);
    // static_record.cpp (issue 27 item 1): a static record's chunk committed to the chain, and
    // where a record stands in the journal when its run (re)starts.
    Result<void> on_static_chunk(const runner::StaticChunk& chunk);
    runner::StaticResume on_static_resume(std::size_t run, std::size_t record);
    void on_progress(const runner::Progress& p);
    // A runner started at `from_run` stopped with `error`: the interrupted run's readings go,
    // and the stop is handled by what asked for it. False when the thread must end.
    bool on_runner_stopped(std::size_t from_run, const Error& error);
    void on_shutdown_checkpoint();
    void on_journal_fault(const std::string& at);  // `at`: "run 3/12", the run redone
    void on_operator_pause();
    void on_suspension(const std::string& at);  // waits until the conditions hold again
    void on_run_fault(const Error& error);
    void finish();
    // Waits while paused; returns false when the thread must end (abort or shutdown).
    bool wait_paused();
    // Waits until the suspenders have settled; false when the thread must end.
    bool wait_suspended();
    // True when every device is up again; a failure is logged once per distinct error.
    bool reconnect_devices();
    // After a reconnect: every device link answers a status read (issue 24.2).
    bool devices_answer();
    // The devices' statistics: shown in status() (since the devices were made), and each run's
    // own returned for the journal (what they did since the last call).
    std::vector<journal::RunDeviceStats> take_device_stats(const std::string& run_key);
    void refresh_device_status();
    void poll_laboratory(bool force);
    Stop pending_stop() const;
    bool interrupt_check();
    bool prompt(const std::string& text);
    // The runner's warm-up hook (runner::is_warm_up): false to skip a warm-up the instrument
    // already did in this session and has not lost since (issue 24.1).
    bool warm_up(const engine::Op& op, double duration_s);
    // What the session knew before a restart: the prompts confirmed, the warm-up done.
    void recall_premises();
    // From on_progress: the op after the warm-up has begun, so the warm-up is done.
    void note_warm_up_progress(std::size_t op);
    // A fault broke what a confirmed prompt or the warm-up stood for: power (both are redone)
    // or the table's zero (the prompts are asked again).
    void premise_broken(bool power, const std::string& why);
    // status()'s suspenders: every condition of this suspension, those that cleared and are
    // settling marked so, so a suspended session never shows "suspended no".
    void show_suspenders();
    // After the readings of these (uncommitted) runs were discarded: the status forgets them.
    void forget_discarded(const std::vector<std::string>& run_keys);
    void set_state(journal::SessionState s, const std::string& reason);
    // The session cannot go on: journalled broken with `why` (never left running).
    void mark_broken(const std::string& why);
    void event(journal::EventKind kind, const std::string& reason);
    void publish(const std::string& kind, const Json& fields);
    double station_now() const;
    void beat();
    // Sleeps `s` of station time (a virtual clock: at its pace), or real time, waking for a
    // command; false when the thread must end.
    bool nap(double s);

    SessionConfig config_;
    EventFn on_event_;
    std::thread thread_;
    std::unique_ptr<journal::Journal> journal_;
    std::unique_ptr<Clock> clock_;
    drivers::StationDevices devices_;
    Suspenders suspenders_;
    std::optional<double> last_poll_s_;
    std::vector<analysis::Flag> between_flags_;     // raised since the last run ended
    std::vector<drivers::DeviceStats> stats_base_;  // each device's at the last run's end
    std::string reconnect_error_;                   // the last reconnect's failure, described

    mutable std::mutex mutex_;
    std::condition_variable cv_;
    journal::SessionState state_ = journal::SessionState::running;
    std::string reason_;
    Json device_status_ = Json::array();  // the devices' state and statistics, for status()
    bool state_recorded_ = true;
    bool shutdown_ = false;
    std::optional<std::string> fault_;  // journal_lost()'s reason, until the loop acts on it
    bool abort_ = false;
    std::string abort_by_;
    bool pause_deferred_ = false;
    bool pause_immediate_ = false;
    bool boundary_pause_ = false;  // a deferred pause has reached its run boundary
    bool resume_ = false;
    bool suspend_ = false;
    struct PendingPrompt {
        std::string id;
        std::string text;
    };
    std::optional<PendingPrompt> prompt_;
    bool confirmed_ = false;
    int prompts_ = 0;
    // Issue 24.1: a redone run repeats only what the measurement needs.
    std::vector<std::string> confirmed_prompts_;  // texts confirmed, premises intact
    bool warmed_up_ = false;                      // a warm-up completed, power kept since
    std::optional<std::size_t> warm_up_op_;       // the warm-up dwell under way
    std::string premise_why_;                     // why the premises were last dropped
    // Status.
    std::string step_;
    std::optional<std::size_t> run_;
    double percent_ = 0.0;
    double eta_s_ = 0.0;
    double elapsed_s_ = 0.0;
    std::size_t committed_ = 0;
    std::deque<Json> last_readings_;
    struct ShownSuspender {
        Tripped tripped;
        bool cleared = false;  // holds again, settling
    };
    std::vector<ShownSuspender> suspended_by_;
    Json
        environment_;  // the laboratory's last reading: null, or {temperature_c, humidity_pct, t_s}
    std::chrono::steady_clock::time_point last_progress_event_{};
    std::atomic<std::int64_t> heartbeat_ns_{0};
    std::atomic<bool> done_{false};
};

}  // namespace gyrocal::session
