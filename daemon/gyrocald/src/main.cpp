// gyrocald: the station daemon. `gyrocald --config FILE` (see config/gyrocald.yaml.in).
//
// Start-up order: the config (exit 2 on any error, before anything else happens; --check then
// checks every station file, the tokens file and the station key and stops), the log, the station
// key (exit 2 when it is refused; made when absent), the journal, the plugins,
// the tokens file (exit 2 when it is bad), the stations (their drivers connected once), the
// unfinished sessions resumed, the socket; then READY=1 to systemd. SIGTERM and SIGINT stop
// every session's table, checkpoint it and exit 0.

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/plugin_registry.hpp"
#include "gyrocal/daemon/config.hpp"
#include "gyrocal/daemon/logging.hpp"
#include "gyrocal/daemon/sd_notify.hpp"
#include "gyrocal/daemon/server.hpp"
#include "gyrocal/http/http_server.hpp"
#include "gyrocal/journal/station_key.hpp"
#include "gyrocal/station/station.hpp"
#include "gyrocal/tokens/token_store.hpp"
#include "http_front.hpp"
#include "station_key_start.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadConfig = 2;

// --check: the configuration (already read), then every station file of its `stations:`
// folder with the checker behind `start` (each file read once and checked whole, its devices
// made through the plugins and let go unconnected). Creates nothing, connects nothing.
int check(const gyrocal::daemon::DaemonConfig& config, const std::string& config_file) {
    gyrocal::drivers::PluginRegistry registry;
    const auto plugin_dir =
        config.plugins ? *config.plugins : gyrocal::drivers::PluginRegistry::default_directory();
    for (const auto& e : registry.load_directory(plugin_dir)) {
        std::cerr << "gyrocald: warning: plugins: " << e.message << "\n";
    }
    std::error_code ec;
    const auto files = gyrocal::daemon::list_station_files(config.stations, ec);
    if (ec) {
        std::cerr << "gyrocald: error: stations: " << config.stations.string() << ": "
                  << ec.message() << "\n";
        return kExitBadConfig;
    }
    if (files.empty()) {
        std::cerr << "gyrocald: warning: no station files (*.yaml) in " << config.stations.string()
                  << "\n";
    }
    bool valid = true;
    for (const auto& f : files) {
        try {
            (void)gyrocal::station::load_station(f, &registry);
            std::cout << f.string() << ": valid\n";
        } catch (const gyrocal::InputError& e) {
            valid = false;
            for (const auto& d : e.diagnostics()) {
                std::cerr << "gyrocald: error: " << d.describe() << "\n";
            }
        }
    }
    if (!valid) {
        return kExitBadConfig;
    }
    try {
        (void)gyrocal::tokens::TokenStore::load(config.tokens_file);
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            std::cerr << "gyrocald: error: " << d.describe() << "\n";
        }
        return kExitBadConfig;
    }
    // The station key, when there is one (a missing one is made at start).
    if (std::filesystem::exists(config.station_key, ec)) {
        if (auto key = gyrocal::journal::StationKey::load(config.station_key); !key) {
            std::cerr << "gyrocald: error: station key: " << key.error().message << "\n";
            return kExitBadConfig;
        }
    }
    std::cout << config_file << ": valid\n";
    return kExitOk;
}

// Issue 30 item 9, a journal that does not vanish: the journal's identity (Journal::identity)
// is kept beside it in `<database>.id`. Where one was kept, a missing journal (which opening
// would create empty) or another journal at its path stops the start, unless `--new-journal`
// says a new one is meant; the sessions and readings are never lost without a word.
std::filesystem::path identity_file(const gyrocal::daemon::DaemonConfig& config) {
    return config.database.string() + ".id";
}

std::string kept_identity(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::string uuid;
    in >> uuid;
    return uuid;
}

// Before the journal is opened: a kept identity and no journal file.
bool journal_vanished(const gyrocal::daemon::DaemonConfig& config, const std::string& kept) {
    if (kept.empty() || std::filesystem::exists(config.database)) {
        return false;
    }
    spdlog::critical(
        "journal: {} is missing, but this station kept journal {} there (its identity is in {}): "
        "its sessions and readings would be gone. Restore the file (from the backup), or start "
        "gyrocald with --new-journal to begin a new, empty journal",
        config.database.string(), kept, identity_file(config).string());
    return true;
}

// After: another journal is refused, a first one or a new one asked for is recorded.
bool identity_accepted(const gyrocal::daemon::DaemonConfig& config,
                       const gyrocal::journal::Journal& journal, const std::string& kept,
                       bool new_journal) {
    const auto id = journal.identity();
    if (!id || id.value().empty()) {
        spdlog::critical("journal: {}: no identity: {}", config.database.string(),
                         id ? std::string{"none stored"} : id.error().describe());
        return false;
    }
    if (id.value() == kept) {
        return true;
    }
    if (!kept.empty() && !new_journal) {
        spdlog::critical(
            "journal: {} is journal {}, not {}, the one this station kept (its identity is in "
            "{}): the file was replaced. Restore the station's journal, or start gyrocald with "
            "--new-journal to go on with this one",
            config.database.string(), id.value(), kept, identity_file(config).string());
        return false;
    }
    const auto file = identity_file(config);
    const auto tmp = file.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::trunc);
        out << id.value() << "\n";
        out.flush();
        if (!out) {
            spdlog::critical("journal: cannot write its identity to {}", tmp);
            return false;
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        spdlog::critical("journal: cannot write its identity to {}: {}", file.string(),
                         ec.message());
        return false;
    }
    if (kept.empty()) {
        spdlog::info("journal: {} is journal {} (recorded in {})", config.database.string(),
                     id.value(), file.string());
    } else {
        spdlog::warn("journal: --new-journal: {} is journal {} now, in place of {}",
                     config.database.string(), id.value(), kept);
    }
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    std::string config_file;
    bool check_only = false;
    bool new_journal = false;
    CLI::App app{"gyrocald: the station daemon", "gyrocald"};
    app.add_option("--config", config_file, "the daemon's configuration (gyrocald.yaml)")
        ->required()
        ->type_name("FILE");
    app.add_flag("--check", check_only,
                 "validate the configuration and every station file, and exit (0 valid, 2 not)");
    app.add_flag("--new-journal", new_journal,
                 "start on a new, empty journal where this station kept another (issue 30 item 9)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << app.help();
        return kExitOk;
    } catch (const CLI::ParseError& e) {
        // An unknown argument is the problem to name, even when --config is missing too.
        const auto extras = app.remaining();
        std::cerr << "gyrocald: "
                  << (extras.empty() ? std::string{e.what()}
                                     : "The following argument was not expected: " + extras.front())
                  << "\nsee 'gyrocald --help'\n";
        return kExitBadConfig;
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
        return check(config, config_file);
    }
    try {
        gyrocal::daemon::make_logger(config.log);
    } catch (const std::exception& e) {
        std::cerr << "gyrocald: error: log: " << e.what() << "\n";
        return kExitBadConfig;
    }
    // A client that goes away mid-reply must not kill the daemon.
    std::signal(SIGPIPE, SIG_IGN);
    // The soft descriptor limit up to the hard one (systemd's default soft limit of 1024 is
    // for select(); Asio uses epoll). The server gives clients at most half of it.
    if (struct rlimit nofile{};
        ::getrlimit(RLIMIT_NOFILE, &nofile) == 0 && nofile.rlim_cur < nofile.rlim_max) {
        nofile.rlim_cur = std::min<rlim_t>(nofile.rlim_max, 65536);
        (void)::setrlimit(RLIMIT_NOFILE, &nofile);
    }

    // One daemon per journal: a second one must not resume (and so disturb) the first one's
    // sessions, nor touch its devices. The lock goes with the process, even on SIGKILL.
    const std::string lock_path = config.database.string() + ".lock";
    const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0640);
    if (lock_fd < 0 || ::flock(lock_fd, LOCK_EX | LOCK_NB) != 0) {
        spdlog::critical("{}: {}", lock_path,
                         lock_fd < 0 ? std::strerror(errno)
                                     : "another gyrocald has this journal open; stop it first");
        return kExitFailure;
    }

    const std::string kept = kept_identity(identity_file(config));
    if (!new_journal && journal_vanished(config, kept)) {
        return kExitFailure;
    }
    if (!gyrocal::daemon::install_station_key(config)) {
        return kExitBadConfig;
    }
    auto journal = gyrocal::journal::Journal::open(config.database);
    if (!journal) {
        spdlog::critical("journal: {}", journal.error().describe());
        return kExitFailure;
    }
    if (!identity_accepted(config, journal.value(), kept, new_journal)) {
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
    // The server reads the tokens file (docs/console.md "Tokens"): a bad one is a bad
    // configuration.
    std::unique_ptr<gyrocal::daemon::Server> owned;
    try {
        owned = std::make_unique<gyrocal::daemon::Server>(io, config, std::move(journal.value()),
                                                          registry);
    } catch (const gyrocal::InputError& e) {
        for (const auto& d : e.diagnostics()) {
            spdlog::critical("tokens: {}", d.describe());
        }
        return kExitBadConfig;
    }
    gyrocal::daemon::Server& server = *owned;
    // Before any session thread starts: a SIGTERM from here on stops every table under control.
    boost::asio::signal_set signals(io, SIGTERM, SIGINT);
    server.probe_stations();
    server.resume_unfinished();
    if (auto r = server.listen(); !r) {
        spdlog::critical("{}", r.error().describe());
        server.stop();
        return kExitFailure;
    }
    // The web console (docs/console.md "The web console"): a second front on the same sessions,
    // only when configured. Declared after the server, so it goes first.
    std::unique_ptr<gyrocal::daemon::HttpFront> front;
    std::unique_ptr<gyrocal::http::HttpServer> web;
    if (config.http) {
        front = std::make_unique<gyrocal::daemon::HttpFront>(server);
        web = std::make_unique<gyrocal::http::HttpServer>(io, *config.http, *front);
        if (auto r = web->listen(); !r) {
            spdlog::critical("{}", r.error().describe());
            server.stop();
            return kExitFailure;
        }
    }
    signals.async_wait([&](const boost::system::error_code& ec, int signo) {
        if (ec) {
            return;
        }
        spdlog::info("{}: stopping every table and checkpointing", strsignal(signo));
        gyrocal::daemon::sd_notify("STOPPING=1");
        if (web) {
            web->stop();
        }
        server.stop();
        io.stop();
    });
    server.ready();
    // Every request handler answers its own errors; should anything still escape a handler,
    // the loop goes on (Asio allows run() again) rather than the station going down.
    for (;;) {
        try {
            io.run();
            break;
        } catch (const std::exception& e) {
            spdlog::critical("an event handler failed: {}; the daemon goes on", e.what());
        } catch (...) {
            spdlog::critical(
                "an event handler failed with an unknown exception; the daemon "
                "goes on");
        }
    }
    spdlog::info("gyrocald stopped");
    return kExitOk;
}
