#pragma once
// gyrocal-archive's records commands (issue 26 item 3; gyrocal-archive(8) "serve"), declared on
// the program's CLI11 app by the archive's main():
//
//   gyrocal-archive serve [--listen ADDR:PORT] [--tokens FILE] [--database CONNINFO]
//   gyrocal-archive token create --name NAME [--tokens FILE]
//   gyrocal-archive token revoke --name NAME [--tokens FILE]
//
// serve runs the records page (page_server.hpp) until SIGTERM; token makes and revokes its
// tokens (scope records), printed once, kept as salted hashes as the console's are.

#include <CLI/CLI.hpp>
#include <atomic>
#include <functional>
#include <optional>
#include <string>

namespace gyrocal::records {

inline constexpr const char* kDefaultListen = "127.0.0.1:8471";
inline constexpr const char* kDefaultTokens = "/var/lib/gyrocal-archive/tokens.json";

struct ArchiveCommands {
    CLI::App* serve = nullptr;
    CLI::App* token = nullptr;
    CLI::App* token_create = nullptr;
    CLI::App* token_revoke = nullptr;
    std::string listen = kDefaultListen;
    std::string tokens = kDefaultTokens;
    std::string database;  // empty: the configuration's
    std::string name;
};

inline void add_archive_commands(CLI::App& app, ArchiveCommands& c) {
    c.serve = app.add_subcommand("serve", "serve the records page (read-only) on loopback");
    c.serve->add_option("--listen", c.listen,
                        "ADDRESS:PORT, loopback only (default 127.0.0.1:8471)");
    c.serve->add_option("--tokens", c.tokens,
                        "the tokens file (default " + std::string{kDefaultTokens} + ")");
    c.serve->add_option("--database", c.database, "the archive (default: the configuration's)");
    c.token = app.add_subcommand("token", "the records page's tokens: create, revoke");
    c.token->require_subcommand(1, 1);
    c.token_create = c.token->add_subcommand("create", "make a records token and print it, once");
    c.token_revoke = c.token->add_subcommand("revoke", "revoke a records token");
    for (CLI::App* sub : {c.token_create, c.token_revoke}) {
        sub->add_option("--name", c.name, "the token's name")->required();
        sub->add_option("--tokens", c.tokens,
                        "the tokens file (default " + std::string{kDefaultTokens} + ")");
    }
}

// Whether one of the commands that need no configuration file was parsed: token, or serve
// given --database.
inline bool needs_no_config(const ArchiveCommands& c) {
    return (c.token != nullptr && c.token->parsed()) ||
           (c.serve != nullptr && c.serve->parsed() && !c.database.empty());
}

// Runs the command parsed, or nothing when none of these was. `config_database` gives the
// configuration's database (called only when serve has no --database).
std::optional<int> run_archive_commands(const ArchiveCommands& c,
                                        const std::function<std::string()>& config_database,
                                        const std::atomic<bool>& stop);

}  // namespace gyrocal::records
