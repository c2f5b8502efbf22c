#pragma once
// The `gyrocal` command line, as a library so tests can drive it in-process.

#include <iosfwd>
#include <span>
#include <string>

namespace gyrocal::cli {

// Exit codes (README "CLI"): 0 success; 1 an unexpected failure, or the daemon refused a
// request; 2 bad input or usage (a malformed file, an invalid option, a bad_request reply),
// with nothing written to standard output; 3 the daemon cannot be reached (or speaks another
// protocol major).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnreachable = 3;

// The daemon's socket when --socket is not given: $GYROCAL_SOCKET, else
// /run/gyrocald/gyrocald.sock.
std::string default_socket_path();

// args excludes the program name: [--socket PATH] [--timeout SECONDS] <command> [...]. Output
// goes to `out`, diagnostics to `err`.
int run(std::span<const std::string> args, std::ostream& out, std::ostream& err);

// `gyrocal analyze FILE [--station FILE] [--json] [--k N] [--welch] [--consistency V]`
int analyze_command(std::span<const std::string> args, std::ostream& out, std::ostream& err);

// `gyrocal run --station S --procedure P --out DIR [...]`: a calibration in-process. Exit 2
// only before anything moved; once the run has begun every failure (a device, a prompt, the
// analysis of a listed item) is exit 1, with DIR/raw.csv holding the readings taken.
int run_command(std::span<const std::string> args, std::ostream& out, std::ostream& err);

// `gyrocal drivers [--plugins DIR]`: exit 1 when a plugin in DIR failed to load.
int drivers_command(std::span<const std::string> args, std::ostream& out, std::ostream& err);

// `gyrocal validate --station S --procedure P [--json]`: a dry run; exit 2 on any error.
int validate_command(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace gyrocal::cli
