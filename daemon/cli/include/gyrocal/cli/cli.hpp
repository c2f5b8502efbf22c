#pragma once
// The `gyrocal` command line, as a library so tests can drive it in-process.

#include <iosfwd>
#include <span>
#include <string>

namespace gyrocal::cli {

// Exit codes (docs/operating.md "The command line"): 0 success; 1 an unexpected failure, or the
// daemon refused a request; 2 bad input or usage (a malformed file, an invalid option, a
// bad_request reply), with nothing written to standard output; 3 the daemon cannot be reached (or
// speaks another protocol major).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnreachable = 3;

// The daemon's socket when --socket is not given: $GYROCAL_SOCKET, else
// /run/gyrocald/gyrocald.sock.
std::string default_socket_path();

// args excludes the program name: [--socket PATH] [--timeout SECONDS] <command> [...]. Output
// (and `--help`) goes to `out`, diagnostics and usage errors to `err`.
int run(std::span<const std::string> args, std::ostream& out, std::ostream& err);

}  // namespace gyrocal::cli
