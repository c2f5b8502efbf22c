// gyrocal-archive (issue 26 item 1; gyrocal-archive(8)): follows stations' journals read-only
// and mirrors them into PostgreSQL.
//
//   gyrocal-archive [--config FILE]            follow every journal until SIGTERM
//   gyrocal-archive --once [--config FILE]     one pass, then exit (cron)
//   gyrocal-archive --verify [--station S]     recompute every chain from PostgreSQL's copy
//   gyrocal-archive migrate [--config FILE]    apply the schema's pending migrations
//   gyrocal-archive serve [--listen A:P]       the records page (records/page, issue 26 item 3)
//   gyrocal-archive token create|revoke        the records page's tokens
//
// Exit 0; 1 when the pass, the migration or a chain failed; 2 for a bad command line or
// configuration (before anything is connected).

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <iostream>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/archive/archiver.hpp"
#include "gyrocal/archive/config.hpp"
#include "gyrocal/archive/migrations.hpp"
#include "gyrocal/archive/verify.hpp"
#include "gyrocal/records/archive_commands.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadConfig = 2;

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_signal(int /*signal*/) {
    g_stop = true;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"gyrocal-archive: mirrors stations' journals into PostgreSQL"};
    std::string config_file = "/etc/gyrocal/archive.yaml";
    bool once = false;
    bool verify = false;
    bool verbose = false;
    std::string station;
    app.add_option("--config", config_file, "the configuration (archive.yaml)");
    app.add_flag("--once", once, "one pass over every journal, then exit");
    app.add_flag("--verify", verify, "recompute every session's chain from PostgreSQL's copy");
    app.add_option("--station", station, "with --verify: only this station's journals");
    app.add_flag("-v,--verbose", verbose, "log each session copied");
    auto* migrate_cmd = app.add_subcommand("migrate", "apply the schema's pending migrations");
    // The records page and its tokens (issue 26 item 3; records/page).
    gyrocal::records::ArchiveCommands records;
    gyrocal::records::add_archive_commands(app, records);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? kExitOk : kExitBadConfig;
    }
    std::signal(SIGTERM, on_signal);
    std::signal(SIGINT, on_signal);
    // A token, or the page given its database, needs no configuration file.
    if (gyrocal::records::needs_no_config(records)) {
        return *gyrocal::records::run_archive_commands(
            records, [] { return std::string{}; }, g_stop);
    }

    auto log = std::make_shared<spdlog::logger>("gyrocal-archive",
                                                std::make_shared<spdlog::sinks::stderr_sink_mt>());
    log->set_pattern("%Y-%m-%dT%H:%M:%S.%e gyrocal-archive: [%l] %v");
    log->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
    log->flush_on(spdlog::level::debug);

    gyrocal::archive::ArchiveConfig config;
    try {
        config = gyrocal::archive::load_archive_config(config_file);
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            std::cerr << "gyrocal-archive: error: " << d.describe() << "\n";
        }
        return kExitBadConfig;
    }

    if (auto served = gyrocal::records::run_archive_commands(
            records, [&config] { return config.database; }, g_stop)) {
        return *served;
    }
    try {
        if (migrate_cmd->parsed()) {
            pqxx::connection pg(config.database);
            const auto applied = gyrocal::archive::migrate(pg);
            for (const int v : applied) {
                std::cout << "applied migration " << v << "\n";
            }
            std::cout << "schema at version " << gyrocal::archive::latest_migration() << "\n";
            return kExitOk;
        }
        if (verify) {
            pqxx::connection pg(config.database);
            const auto outcome = gyrocal::archive::verify_archive(
                pg, std::cout, station.empty() ? std::nullopt : std::optional{station});
            std::cout << outcome.sessions << " session(s) verified, " << outcome.broken
                      << " broken\n";
            return outcome.broken == 0 ? kExitOk : kExitFailure;
        }
    } catch (const pqxx::failure& e) {
        std::cerr << "gyrocal-archive: error: " << e.what() << "\n";
        return kExitFailure;
    }

    gyrocal::archive::Archiver archiver(std::move(config), log);
    return archiver.run(g_stop, once);
}
