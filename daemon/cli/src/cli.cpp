#include "gyrocal/cli/cli.hpp"

#include <unistd.h>

#include <cstdlib>
#include <exception>
#include <iostream>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/control/banner.hpp"

namespace gyrocal::cli {

namespace {

void usage(std::ostream& out) {
    out << "usage: gyrocal [--socket PATH] [--timeout SECONDS] <command> [options]\n"
           "\n"
           "offline commands:\n"
           "  analyze FILE [--station FILE] [--json] [--k N] [--welch]\n"
           "                [--consistency from-reference|range] [--certificate FILE\n"
           "                [--instrument-model M] [--instrument-serial S] [--operator NAME]\n"
           "                [--session-id ID]]\n"
           "      re-analyse raw readings (CSV) without a station and print the Appendix B\n"
           "      table, or with --json the results object; --certificate also writes the\n"
           "      certificate PDF\n"
           "  run --station FILE --procedure FILE --out DIR [--json] [--instrument-model M]\n"
           "      [--instrument-serial S] [--operator NAME] [--session-id ID] [--plugins DIR] "
           "[--yes]\n"
           "      [--laboratory FILE] [--customer C] [--customer-address A] [--manufacturer M]\n"
           "      [--language zh-en|zh|en] [--override REASON] [--date YYYY-MM-DD]\n"
           "      run a calibration in-process; writes DIR/raw.csv, results.json, the draft\n"
           "      certificate.pdf and certificate.xml (the DCC); a standard past its due date\n"
           "      is refused unless --override gives the reason, which the certificate states\n"
           "  drivers [--plugins DIR]\n"
           "      list the device driver types the plugins provide, with their parameters\n"
           "  validate --station FILE --procedure FILE [--json]\n"
           "      compile a procedure against the station's limits and print the plan, its\n"
           "      estimated station time and every error (a dry run: nothing moves)\n"
           "\n"
           "daemon commands (talk to gyrocald over its socket; --socket PATH, default\n"
           "$GYROCAL_SOCKET or /run/gyrocald/gyrocald.sock; --timeout SECONDS for a reply, 10):\n"
           "  start --station NAME --procedure PATH --instrument-model M\n"
           "        --instrument-serial S --operator O [--unattended] [--manufacturer M]\n"
           "        [--customer C] [--customer-address A] [--language zh-en|zh|en]\n"
           "        [--override REASON] [--json]\n"
           "      start a session; prints its id alone on the first line of stdout\n"
           "  status [SESSION] [--json]\n"
           "      state, step, run, progress, ETA, readings, suspenders and pending prompt\n"
           "      of a session, or of every live session\n"
           "  watch SESSION\n"
           "      a live progress bar until the session ends: exit 0 finished, 1 aborted or\n"
           "      broken\n"
           "  pause SESSION [--immediate]   resume SESSION   abort SESSION\n"
           "  confirm SESSION [--prompt ID]\n"
           "      control a session (each takes [--operator O] [--json]); pause waits for the\n"
           "      next run boundary unless --immediate\n"
           "  list [--json]           stations and sessions\n"
           "  show SESSION [--json]   a session's journal record and events\n"
           "  results SESSION [--json]\n"
           "      the session's results object (--json: with raw_csv)\n"
           "  certificate SESSION --out FILE [--xml]\n"
           "      the issued certificate (else the draft): its PDF, or with --xml its DCC\n"
           "  export SESSION --out DIR\n"
           "      writes DIR/raw.csv, results.json, certificate.pdf and certificate.xml; a\n"
           "      session that has not finished gets raw.csv only, and exit 1\n"
           "  issue SESSION --signatory NAME [--operator O]\n"
           "        [--replaces NUMBER --correction amendment|substitution --reason WHY]\n"
           "      issue the finished session's certificate: the laboratory's next number,\n"
           "      frozen; prints the number; a correction replaces the current one\n"
           "  subscribe [SESSION]     print event lines (JSON) as they come\n"
           "  verify SESSION [--json]\n"
           "      recompute the session's hash chain in the journal: exit 0 intact, 1 with the\n"
           "      first altered, removed or added row; --journal PATH reads the SQLite file\n"
           "      itself (no daemon)\n"
           "\n"
           "  help       this text\n"
           "  version    the program's version\n"
           "\n"
           "exit codes: 0 success, 1 failure or the daemon refused (busy, not_found,\n"
           "invalid_state, forbidden, internal), 2 bad input or usage (or bad_request),\n"
           "3 gyrocald cannot be reached\n";
}

bool is_client_verb(const std::string& name) {
    for (const char* verb :
         {"start", "status", "watch", "pause", "resume", "abort", "confirm", "list", "show",
          "results", "certificate", "export", "subscribe", "verify", "issue"}) {
        if (name == verb) {
            return true;
        }
    }
    return false;
}

int client_verb(const std::string& verb, std::span<const std::string> args,
                const ClientOptions& options, std::ostream& out, std::ostream& err) {
    if (verb == "start") {
        return start_command(args, options, out, err);
    }
    if (verb == "status") {
        return status_command(args, options, out, err);
    }
    if (verb == "watch") {
        return watch_command(args, options, out, err);
    }
    if (verb == "list") {
        return list_command(args, options, out, err);
    }
    if (verb == "show") {
        return show_command(args, options, out, err);
    }
    if (verb == "results") {
        return results_command(args, options, out, err);
    }
    if (verb == "certificate") {
        return certificate_command(args, options, out, err);
    }
    if (verb == "export") {
        return export_command(args, options, out, err);
    }
    if (verb == "subscribe") {
        return subscribe_command(args, options, out, err);
    }
    if (verb == "verify") {
        return verify_command(args, options, out, err);
    }
    if (verb == "issue") {
        return issue_command(args, options, out, err);
    }
    return control_command(verb, args, options, out, err);
}

// The global options before the command; the number of arguments they take, or a message.
std::optional<std::string> parse_global(std::span<const std::string> args, ClientOptions& options,
                                        std::size_t& used) {
    used = 0;
    while (used < args.size() && args[used].rfind("--", 0) == 0) {
        const std::string& name = args[used];
        if (name != "--socket" && name != "--timeout") {
            break;  // --help, --version
        }
        if (used + 1 >= args.size() || args[used + 1].empty()) {
            return name + " needs a value";
        }
        const std::string& value = args[used + 1];
        if (name == "--socket") {
            options.socket_path = value;
        } else {
            char* end = nullptr;
            const double seconds = std::strtod(value.c_str(), &end);
            if (end == value.c_str() || *end != '\0' || !(seconds > 0.0) || seconds > 86400.0) {
                return "--timeout needs a number of seconds in (0, 86400], got '" + value + "'";
            }
            options.timeout = std::chrono::milliseconds{
                std::max<long long>(1, static_cast<long long>(seconds * 1000.0))};
        }
        used += 2;
    }
    return std::nullopt;
}

}  // namespace

std::string default_socket_path() {
    const char* env = std::getenv("GYROCAL_SOCKET");
    return env != nullptr && *env != '\0' ? std::string{env}
                                          : std::string{"/run/gyrocald/gyrocald.sock"};
}

int run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    ClientOptions options;
    options.socket_path = default_socket_path();
    options.err_is_tty = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
    std::size_t used = 0;
    if (const auto problem = parse_global(args, options, used)) {
        err << "gyrocal: " << *problem << "\n\n";
        usage(err);
        return kExitBadInput;
    }
    args = args.subspan(used);
    if (args.empty()) {
        usage(err);
        return kExitBadInput;
    }
    const std::string& command = args.front();
    const auto rest = args.subspan(1);
    try {
        if (is_client_verb(command)) {
            return client_verb(command, rest, options, out, err);
        }
        if (command == "analyze") {
            return analyze_command(rest, out, err);
        }
        if (command == "run") {
            return run_command(rest, out, err);
        }
        if (command == "drivers") {
            return drivers_command(rest, out, err);
        }
        if (command == "validate") {
            return validate_command(rest, out, err);
        }
        if (command == "help" || command == "--help" || command == "-h") {
            usage(out);
            return kExitOk;
        }
        if (command == "version" || command == "--version") {
            out << "gyrocal " << control::current_version().release << "\n";  // project(VERSION)
            return kExitOk;
        }
    } catch (const std::exception& e) {
        err << "gyrocal: internal error: " << e.what() << "\n";
        return kExitFailure;
    }
    err << "gyrocal: unknown command '" << command << "'\n\n";
    usage(err);
    return kExitBadInput;
}

}  // namespace gyrocal::cli
