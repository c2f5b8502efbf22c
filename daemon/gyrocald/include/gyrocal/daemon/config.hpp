#pragma once
// gyrocald's configuration file (config/gyrocald.yaml.in documents every key). Read and
// checked whole before the daemon does anything: every problem is reported at file:line:column
// (InputError), and gyrocald exits 2.

#include <filesystem>
#include <optional>
#include <string>

#include "gyrocal/alerts/config.hpp"
#include "gyrocal/http/config.hpp"
#include "gyrocal/session/suspenders.hpp"
#include "gyrocal/station/laboratory.hpp"

namespace gyrocal::daemon {

struct LogConfig {
    std::string level = "info";   // trace, debug, info, warn, error
    std::string sink = "stderr";  // stderr, journald, file
    std::filesystem::path file;   // for sink: file
    double max_size_mb = 10.0;
    int max_files = 5;
};

// What one client of the socket may hold of the daemon (gyrocald.yaml `clients:`). Every
// connection costs a file descriptor and its queued replies memory, so both are bounded: a
// careless script or a hostile peer can lose its own connection, never the daemon's.
struct ClientLimits {
    std::size_t max_connections = 64;  // further ones get one `busy` line and are closed
    double idle_s = 600.0;  // a client (not a subscriber) that sends nothing this long is closed
    double partial_line_s = 10.0;  // a line begun and not finished this long closes the client
    std::size_t reply_queue_bytes = 8U << 20U;   // one client's unread replies
    std::size_t total_reply_bytes = 32U << 20U;  // all clients' unread replies together
};

struct DaemonConfig {
    std::string source;  // the file it came from
    std::filesystem::path socket;
    std::optional<std::string> socket_group;
    std::filesystem::path database;
    // The web console's tokens (docs/console.md "Tokens"): their salted hashes. Default: beside the
    // journal, `tokens.json` in the database's folder.
    std::filesystem::path tokens_file;
    // The station's Ed25519 key (issue 30 item 2; docs/certificate.md "The records'
    // integrity"), which signs every chain head: a PEM file of mode 0600. Default: beside the
    // journal, `station-key.pem` in the database's folder; made there at the first start when
    // absent (the package's postinst makes it at install).
    std::filesystem::path station_key;
    // The laboratory's key for the issued DCC's XML signature (issue 30 item 3; docs/
    // certificate.md "The signed DCC"): an RSA PEM key with its X.509 certificate beside it as
    // `<key>.crt` (gyrocal key create --dcc). Default: `dcc-key.pem` beside the journal; an
    // issued DCC is signed when the key is there, issued unsigned (with a warning) when not.
    std::filesystem::path dcc_key;
    std::optional<std::filesystem::path> plugins;  // default: PluginRegistry::default_directory()
    std::filesystem::path stations;
    std::filesystem::path procedures;
    LogConfig log;
    double sim_speed =
        0.0;  // simulated stations' pace: station s per real s; 0 as fast as possible
    session::SuspenderLimits suspenders;
    double watchdog_stall_s = 120.0;
    // Issue 24 item 5 (docs/operating.md "Before a night"): `start` makes the preflight's
    // checks and refuses on a failure unless the request gives an override reason.
    bool preflight_before_start = true;
    // The environment history's period: one sample of each station's sensor this often,
    // kept 24 h in the journal's folder (environment/STATION.history).
    double environment_sample_s =
        60.0;  // a session thread silent this long stops the watchdog pings
    std::size_t subscriber_queue_bytes = 1 << 20;  // a subscriber further behind is dropped
    ClientLimits clients;
    // `laboratory: FILE`: who issues the certificates (docs/certificate.md "Laboratory file"), read
    // and parsed with the configuration; every session snapshots it at start.
    std::optional<station::Laboratory> laboratory;
    // `http:`: the web console (docs/console.md "The web console"); no listener without it.
    std::optional<http::HttpConfig> http;
    // `alerts:` (docs/console.md "Alerts"): webhooks and commands for the unattended night; none
    // when the key is absent.
    std::optional<alerts::AlertsConfig> alerts;
};

// Relative paths resolve against the file's folder. Throws InputError.
DaemonConfig load_daemon_config(const std::filesystem::path& file);

}  // namespace gyrocal::daemon
