// Archiver::run: the pass every poll_ms, and the reconnects (archiver.hpp).

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "gyrocal/archive/archiver.hpp"
#include "gyrocal/archive/migrations.hpp"
#include "journal_source.hpp"
#include "pg_errors.hpp"

namespace gyrocal::archive {

namespace {

using std::chrono::milliseconds;

// Sleeps `d`, waking early when `stop` is set (SIGTERM ends the program within 50 ms).
void nap(milliseconds d, const std::atomic<bool>& stop) {
    const auto until = std::chrono::steady_clock::now() + d;
    while (!stop && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::min(milliseconds{50}, d));
    }
}

constexpr milliseconds kFirstBackoff{200};
constexpr milliseconds kMaxBackoff{5000};

}  // namespace

int Archiver::run(const std::atomic<bool>& stop, bool once) {
    std::unique_ptr<pqxx::connection> pg;
    milliseconds backoff = kFirstBackoff;
    bool lost = false;
    const auto retry = [&](const std::string& what) {
        log_->warn("{}; trying again in {:.1f} s", what,
                   static_cast<double>(backoff.count()) / 1e3);
        nap(backoff, stop);
        backoff = std::min(backoff * 2, kMaxBackoff);
    };
    while (!stop) {
        if (!pg) {
            try {
                pg = std::make_unique<pqxx::connection>(config_.database);
                const int version = applied_version(*pg);
                if (version != latest_migration()) {
                    log_->error(
                        "the database's schema is version {}, this program's {}: run "
                        "`gyrocal-archive migrate` first",
                        version, latest_migration());
                    pg.reset();
                    if (once) {
                        return 1;
                    }
                    retry("waiting for the migration");
                    continue;
                }
                if (lost) {
                    log_->info("reconnected to the database; copying from its high-water marks");
                } else {
                    log_->info("connected to the database; following {} journal(s) every {} ms",
                               config_.journals.size(), config_.poll_ms);
                }
                lost = false;
                backoff = kFirstBackoff;
                mark_all_dirty();
            } catch (const pqxx::failure& e) {
                pg.reset();
                if (once) {
                    log_->error("cannot reach the database: {}", e.what());
                    return 1;
                }
                lost = true;
                retry(std::string{"cannot reach the database: "} + e.what());
                continue;
            }
        }
        try {
            const PassResult r = pass(*pg);
            if (once) {
                log_->info("{} session(s) copied, {} rows", r.sessions_copied, r.rows_copied);
                return r.complete ? 0 : 1;
            }
        } catch (const pqxx::failure& e) {
            if (!connection_lost(e, *pg)) {
                log_->error("the pass failed: {}", e.what());
            } else {
                log_->warn("lost the database connection ({}); reconnecting", e.what());
                pg.reset();
                lost = true;
                if (once) {
                    return 1;
                }
                continue;
            }
            if (once) {
                return 1;
            }
        }
        nap(milliseconds{config_.poll_ms}, stop);
    }
    return 0;
}

}  // namespace gyrocal::archive
