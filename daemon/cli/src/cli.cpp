#include "gyrocal/cli/cli.hpp"

#include <exception>
#include <ostream>

namespace gyrocal::cli {

namespace {

constexpr const char* kVersion = "0.1.0";

void usage(std::ostream& out) {
    out << "usage: gyrocal <command> [options]\n"
           "\n"
           "commands:\n"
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
           "      run a calibration in-process; writes DIR/raw.csv, results.json and\n"
           "      certificate.pdf\n"
           "  drivers [--plugins DIR]\n"
           "      list the device driver types the plugins provide, with their parameters\n"
           "  validate --station FILE --procedure FILE [--json]\n"
           "      compile a procedure against the station's limits and print the plan, its\n"
           "      estimated station time and every error (a dry run: nothing moves)\n"
           "  help       this text\n"
           "  version    the program's version\n"
           "\n"
           "exit codes: 0 success, 1 unexpected failure, 2 bad input or usage\n";
}

}  // namespace

int run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    if (args.empty()) {
        usage(err);
        return kExitBadInput;
    }
    const std::string& command = args.front();
    const auto rest = args.subspan(1);
    try {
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
            out << "gyrocal " << kVersion << "\n";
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
