#pragma once
// The client verbs of the command line (notes/api.md "CLI"): each sends requests to gyrocald
// over a ClientConnection and renders the replies. Private to the cli library; cli.cpp
// dispatches to them.

#include <chrono>
#include <iosfwd>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "gyrocal/cli/client_connection.hpp"
#include "gyrocal/control/wire.hpp"

namespace gyrocal::cli {

// What the global options say, and what the terminal is.
struct ClientOptions {
    std::string socket_path;
    std::chrono::milliseconds timeout{10000};  // connect and reply timeout (--timeout)
    bool err_is_tty = false;                   // standard error is a terminal: redraw with \r
};

// The verb's arguments: positionals, options with a value, flags.
struct VerbArgs {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;
    std::set<std::string> flags;

    bool flag(const std::string& name) const { return flags.count(name) != 0; }
    std::optional<std::string> value(const std::string& name) const;
};

// Reads `args` against the options the verb takes; a message on anything else, on a missing
// value, or on more positionals than `max_positional`.
std::optional<std::string> parse_verb_args(std::span<const std::string> args,
                                           const std::set<std::string>& with_value,
                                           const std::set<std::string>& flags,
                                           std::size_t max_positional, VerbArgs& parsed);

// Prints "gyrocal VERB: problem" and the verb's usage line; returns kExitBadInput.
int usage_error(std::ostream& err, const std::string& verb, const std::string& problem);

// The connection, or nullptr after printing why there is none to `err`.
std::unique_ptr<ClientConnection> connect(const ClientOptions& options, std::ostream& err);

// One request on a connection. On an ok reply `body` is the reply without "id" and "ok" and
// the result is kExitOk; otherwise the error is printed and the result is the exit code:
// 1 for a daemon refusal (busy, not_found, invalid_state, forbidden, internal) or a failed
// exchange (timeout, connection lost), 2 for bad_request, unknown_verb and oversized.
int exchange(ClientConnection& connection, const control::Command& command, control::Json& body,
             std::ostream& err, std::vector<control::Json>* events = nullptr);
// connect() and exchange() for a verb that sends one request (3 when unreachable).
int call(const ClientOptions& options, const control::Command& command, control::Json& body,
         std::ostream& err);

// The exit code for an error reply's code.
int exit_code_for(const std::string& error_code);

// "1:02:03" (h:mm:ss) for a duration in seconds; "-" for null or a non-number.
std::string format_hms(const control::Json& seconds);
std::string format_hms(double seconds);
// A JSON scalar as a person reads it: strings bare, null as "-", numbers as they are.
std::string text_of(const control::Json& value);
// 1-based run number from the wire's 0-based index (null before the first run).
std::string run_of(const control::Json& index, const control::Json& count);

// The states after which a session never changes again.
bool is_final_state(const std::string& state);

// The verbs. `args` excludes the verb's name.
int start_command(std::span<const std::string> args, const ClientOptions& options,
                  std::ostream& out, std::ostream& err);
int status_command(std::span<const std::string> args, const ClientOptions& options,
                   std::ostream& out, std::ostream& err);
int issue_command(std::span<const std::string> args, const ClientOptions& options,
                  std::ostream& out, std::ostream& err);
// pause, resume, abort, confirm
int control_command(const std::string& verb, std::span<const std::string> args,
                    const ClientOptions& options, std::ostream& out, std::ostream& err);
int list_command(std::span<const std::string> args, const ClientOptions& options, std::ostream& out,
                 std::ostream& err);
int show_command(std::span<const std::string> args, const ClientOptions& options, std::ostream& out,
                 std::ostream& err);
int results_command(std::span<const std::string> args, const ClientOptions& options,
                    std::ostream& out, std::ostream& err);
int certificate_command(std::span<const std::string> args, const ClientOptions& options,
                        std::ostream& out, std::ostream& err);
int export_command(std::span<const std::string> args, const ClientOptions& options,
                   std::ostream& out, std::ostream& err);
int watch_command(std::span<const std::string> args, const ClientOptions& options,
                  std::ostream& out, std::ostream& err);
int subscribe_command(std::span<const std::string> args, const ClientOptions& options,
                      std::ostream& out, std::ostream& err);
// The session's journal chain, by the daemon or (--journal PATH) from the file itself.
int verify_command(std::span<const std::string> args, const ClientOptions& options,
                   std::ostream& out, std::ostream& err);

// The STATUS object (api.md) as the lines `gyrocal status` prints.
void print_status(std::ostream& out, const control::Json& status);

}  // namespace gyrocal::cli
