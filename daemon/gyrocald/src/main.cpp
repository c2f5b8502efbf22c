// gyrocald: the station daemon. `gyrocald --config FILE` (see config/gyrocald.yaml.in).
//
// Start-up order: the config (exit 2 on any error, before anything else happens), the log,
// the journal, the plugins, the stations (their drivers connected once), the unfinished
// sessions resumed, the socket; then READY=1 to systemd. SIGTERM and SIGINT stop every
// session's table, checkpoint it and exit 0.

#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <cstring>
#include <iostream>
#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/daemon/config.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/daemon/sd_notify.hpp"
#include "gyrocal/daemon/server.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadConfig = 2;

int usage(const char* why) {
    std::cerr << "gyrocald: " << why << "\nusage: gyrocald --config FILE [--check]\n";
    return kExitBadConfig;
}

}  // namespace

int main(int argc, char** argv) {
    std::string config_file;
    bool check_only = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--config" && i + 1 < argc) {
            config_file = argv[++i];
        } else if (a == "--check") {
            check_only = true;
        } else if (a == "--help" || a == "-h") {
            std::cout << "usage: gyrocald --config FILE [--check]\n"
                         "  --check  validate the configuration and exit (0 valid, 2 not)\n";
            return kExitOk;
        } else {
            return usage(("unexpected argument '" + a + "'").c_str());
        }
    }
    if (config_file.empty()) {
        return usage("--config is required");
    }
    gyrocal::daemon::DaemonConfig config;
    try {
        config = gyrocal::daemon::load_daemon_config(config_file);
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            std::cerr << "gyrocald: error: " << d.describe() << "\n";
        }
        return kExitBadConfig;
    }
    if (check_only) {
        std::cout << config_file << ": valid\n";
        return kExitOk;
    }
    try {
        gyrocal::daemon::make_logger(config.log);
    } catch (const std::exception& e) {
        std::cerr << "gyrocald: error: log: " << e.what() << "\n";
        return kExitBadConfig;
    }
    // A client that goes away mid-reply must not kill the daemon.
    std::signal(SIGPIPE, SIG_IGN);

    auto journal = gyrocal::journal::Journal::open(config.database);
    if (!journal) {
        spdlog::critical("journal: {}", journal.error().describe());
        return kExitFailure;
    }
    gyrocal::drivers::PluginRegistry registry;
    const auto plugin_dir =
        config.plugins ? *config.plugins : gyrocal::drivers::PluginRegistry::default_directory();
    for (const auto& e : registry.load_directory(plugin_dir)) {
        spdlog::warn("plugins: {}", e.message);
    }
    spdlog::info("gyrocald starting: config {}, journal {}, plugins {}", config.source,
                 config.database.string(), plugin_dir.string());

    boost::asio::io_context io;
    gyrocal::daemon::Server server(io, config, std::move(journal.value()), registry);
    server.probe_stations();
    server.resume_unfinished();
    if (auto r = server.listen(); !r) {
        spdlog::critical("{}", r.error().describe());
        return kExitFailure;
    }
    boost::asio::signal_set signals(io, SIGTERM, SIGINT);
    signals.async_wait([&](const boost::system::error_code& ec, int signo) {
        if (ec) {
            return;
        }
        spdlog::info("{}: stopping every table and checkpointing", strsignal(signo));
        gyrocal::daemon::sd_notify("STOPPING=1");
        server.stop();
        io.stop();
    });
    server.ready();
    io.run();
    spdlog::info("gyrocald stopped");
    return kExitOk;
}
