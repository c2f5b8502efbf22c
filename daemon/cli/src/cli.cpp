#include "gyrocal/cli/cli.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <ostream>

#include "client_commands.hpp"
#include "commands.hpp"
#include "completion.hpp"
#include "gyrocal/control/banner.hpp"
#include "preflight_command.hpp"
#include "records_command.hpp"

namespace gyrocal::cli {

namespace {

constexpr const char* kFooter =
    "Each command's options: gyrocal <command> --help.\n"
    "\n"
    "The daemon commands talk to gyrocald over its socket: --socket PATH, default\n"
    "$GYROCAL_SOCKET or /run/gyrocald/gyrocald.sock; --timeout SECONDS for a reply, 10.\n"
    "\n"
    "exit codes: 0 success, 1 failure or the daemon refused (busy, not_found,\n"
    "invalid_state, forbidden, internal), 2 bad input or usage (or bad_request),\n"
    "3 gyrocald cannot be reached";

constexpr const char* kOffline = "Offline commands";
constexpr const char* kDaemon = "Daemon commands";
constexpr const char* kOther = "Other commands";

// A value that may not be empty (a name, a reason, a path).
const CLI::Validator kNonEmpty{
    [](std::string& value) { return value.empty() ? std::string{"needs a value"} : std::string{}; },
    "", "non-empty"};

// --k: a coverage factor in (0, 10].
const CLI::Validator kCoverageFactor{
    [](std::string& value) {
        double parsed = 0.0;
        const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), parsed);
        if (ec != std::errc{} || ptr != value.data() + value.size() || !std::isfinite(parsed) ||
            parsed <= 0.0 || parsed > 10.0) {
            return "expected a coverage factor in (0, 10], got '" + value + "'";
        }
        return std::string{};
    },
    "", "coverage factor"};

// --timeout: seconds in (0, 86400].
std::optional<double> seconds_of(const std::string& value) {
    double seconds = 0.0;
    const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), seconds);
    if (ec != std::errc{} || ptr != value.data() + value.size() || !(seconds > 0.0) ||
        seconds > 86400.0) {
        return std::nullopt;
    }
    return seconds;
}
const CLI::Validator kSeconds{
    [](std::string& value) {
        return seconds_of(value) ? std::string{}
                                 : "needs a number of seconds in (0, 86400], got '" + value + "'";
    },
    "", "seconds"};

const std::vector<std::string> kLanguages{"zh-en", "zh", "en"};

// Help text, ended by a newline (CLI11 leaves it off after a footer).
void print_help(std::ostream& out, const std::string& text) {
    out << text << (text.empty() || text.back() != '\n' ? "\n" : "");
}

// --json, as every command that takes it declares it.
CLI::Option* add_json(CLI::App& app, bool& json, const std::string& what = "the reply as JSON") {
    return app.add_flag("--json", json, "print " + what);
}

// An option with a value whose absence means something (std::nullopt).
CLI::Option* add_optional(CLI::App& app, const std::string& name,
                          std::optional<std::string>& target, const std::string& description) {
    return app
        .add_option_function<std::string>(
            name, [&target](const std::string& value) { target = value; }, description)
        ->check(kNonEmpty);
}

// A client verb's value option: never empty.
CLI::Option* add_text(CLI::App& app, const std::string& name, std::string& target,
                      const std::string& description) {
    return app.add_option(name, target, description)->check(kNonEmpty);
}

CLI::Option* add_session(CLI::App& app, std::string& session) {
    return app.add_option("SESSION", session, "the session's id")->required()->type_name("ID");
}

// One command's action, after its options are parsed.
using Action = std::function<int(const ClientOptions&, std::ostream&, std::ostream&)>;

// The whole command line: the CLI11 definitions, the values they fill and what each command
// does with them. Built once per run(); it refers to itself, so it is neither copied nor moved.
class Definitions {
  public:
    Definitions();
    Definitions(const Definitions&) = delete;
    Definitions& operator=(const Definitions&) = delete;

    CLI::App& app() { return app_; }
    const std::string& socket() const { return socket_; }
    const std::string& timeout() const { return timeout_; }
    bool version() const { return version_; }
    // The action of the command parsed, or nullptr when none was.
    const Action* action() const;
    // The whole usage: the commands and one line on each.
    std::string usage() const;

  private:
    // A command: its one line in the usage, what its --help adds below its options, its
    // group in the usage ("": hidden) and its action.
    CLI::App* command(const std::string& name, const std::string& summary,
                      const std::string& details, const char* group, Action action);
    // A command under another (`token create`): its help and its action, no group of its own.
    CLI::App* subcommand(CLI::App& parent, const std::string& name, const std::string& summary,
                         Action action);
    void token_commands();
    void key_commands();
    void offline_commands();
    void daemon_commands();
    void control_verb(const std::string& verb, const std::string& description);

    CLI::App app_{"gyrocal: the calibration station's command line", "gyrocal"};
    std::map<const CLI::App*, Action> actions_;
    std::string socket_;
    std::string timeout_;
    bool version_ = false;

    AnalyzeArgs analyze_;
    AllanArgs allan_;
    RunArgs run_;
    DriversArgs drivers_;
    ProbeArgs probe_;
    ValidateArgs validate_;
    PreflightArgs preflight_;
    StartArgs start_;
    StatusArgs status_;
    std::string watch_;
    std::map<std::string, ControlArgs> control_;  // pause, resume, abort, confirm, reanalyse
    bool list_json_ = false;
    SessionArgs show_;
    SessionArgs results_;
    ExportArgs certificate_;
    ExportArgs export_;
    std::optional<std::string> subscribe_;
    VerifyArgs verify_;
    IssueArgs issue_;
    TokenArgs token_create_;
    bool token_list_json_ = false;
    std::string token_revoke_;
    KeyArgs key_create_;
    KeyArgs key_show_;
    RecordsArgs records_;
    std::optional<std::string> help_command_;
    std::string shell_;
};

Definitions::Definitions() {
    app_.footer(kFooter);
    app_.require_subcommand(0, 1);
    // As before CLI11: an option given twice takes its last value.
    app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    app_.add_option("--socket", socket_,
                    "gyrocald's socket (default $GYROCAL_SOCKET or " +
                        std::string{"/run/gyrocald/gyrocald.sock)"})
        ->type_name("PATH")
        ->check(kNonEmpty);
    app_.add_option("--timeout", timeout_, "seconds to wait for gyrocald's reply (default 10)")
        ->type_name("SECONDS")
        ->check(kSeconds);
    app_.add_flag("--version", version_, "print the program's version");
    offline_commands();
    daemon_commands();

    CLI::App* help =
        command("help", "print this text, or a command's options", "", kOther,
                [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
                    if (!help_command_) {
                        print_help(out, usage());
                        return kExitOk;
                    }
                    for (const CLI::App* sub : app_.get_subcommands({})) {
                        if (sub->get_name() == *help_command_ && !sub->get_group().empty()) {
                            print_help(out, sub->help("gyrocal"));
                            return kExitOk;
                        }
                    }
                    return usage_error(err, "help", "unknown command '" + *help_command_ + "'");
                });
    add_optional(*help, "COMMAND", help_command_, "the command whose options to print");
    command("version", "print the program's version", "", kOther,
            [](const ClientOptions&, std::ostream& out, std::ostream&) {
                out << "gyrocal " << control::current_version().release << "\n";
                return kExitOk;
            });
    // Hidden (no group): the build generates the bash completion script with it.
    CLI::App* completion = command("completion", "print a shell completion script", "", "",
                                   [this](const ClientOptions&, std::ostream& out, std::ostream&) {
                                       out << bash_completion(app_);
                                       return kExitOk;
                                   });
    completion->add_option("SHELL", shell_, "the shell")
        ->required()
        ->check(CLI::IsMember({"bash"}));
}

CLI::App* Definitions::command(const std::string& name, const std::string& summary,
                               const std::string& details, const char* group, Action action) {
    CLI::App* sub = app_.add_subcommand(name, summary);
    sub->group(group);
    sub->footer(details);  // not the program's footer, which it would inherit
    actions_.emplace(sub, std::move(action));
    return sub;
}

CLI::App* Definitions::subcommand(CLI::App& parent, const std::string& name,
                                  const std::string& summary, Action action) {
    CLI::App* sub = parent.add_subcommand(name, summary);
    sub->footer("");
    actions_.emplace(sub, std::move(action));
    return sub;
}

// docs/console.md "Tokens": the web console's bearer tokens, made by the daemon.
void Definitions::token_commands() {
    CLI::App* token =
        app_.add_subcommand("token", "the web console's bearer tokens: create, list, revoke");
    token->group(kDaemon);
    token->footer(
        "create prints the token alone on stdout, once: the daemon keeps only its salted\n"
        "hash. A token's scope: view (every GET), control (also start, pause, resume,\n"
        "abort, confirm, as its operator), admin (as control), issue (every GET and\n"
        "issue, as its operator: a signatory of the laboratory file).");
    token->require_subcommand(1, 1);

    CLI::App* create =
        subcommand(*token, "create", "make a token and print it, once",
                   [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                       return token_create_command(token_create_, options, out, err);
                   });
    add_text(*create, "--name", token_create_.name, "the token's name (unique, at most 64 bytes)")
        ->required()
        ->type_name("NAME");
    create->add_option("--scope", token_create_.scope, "what the token may do")
        ->required()
        ->check(CLI::IsMember({"view", "control", "admin", "issue"}));
    add_optional(*create, "--operator", token_create_.operator_name,
                 "the operator the token acts as (default its name)")
        ->type_name("NAME");

    CLI::App* list =
        subcommand(*token, "list", "the tokens (never their hashes)",
                   [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                       return token_list_command(token_list_json_, options, out, err);
                   });
    add_json(*list, token_list_json_);

    CLI::App* revoke =
        subcommand(*token, "revoke", "revoke a token: refused from the next request on",
                   [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                       return token_revoke_command(token_revoke_, options, out, err);
                   });
    add_text(*revoke, "NAME", token_revoke_, "the token's name")->required();
}

void Definitions::offline_commands() {
    CLI::App* analyze = command(
        "analyze", "re-analyse raw readings (CSV) and print the Appendix B table",
        "Without --station the analysis takes Appendix A's own figures. --json prints the\n"
        "results object instead of the table; --certificate also writes the certificate PDF.",
        kOffline, [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return analyze_command(analyze_, out, err);
        });
    analyze->add_option("FILE", analyze_.data, "the raw readings (CSV)")
        ->required()
        ->type_name("FILE");
    add_optional(*analyze, "--station", analyze_.station, "the station whose Type B inputs to use")
        ->type_name("FILE");
    add_json(*analyze, analyze_.json, "the results object as JSON");
    CLI::Option* welch =
        analyze->add_flag("--welch", analyze_.welch, "coverage factor k = t95(ν_eff)");
    analyze
        ->add_option_function<double>(
            "--k", [this](const double& k) { analyze_.k = k; },
            "a fixed coverage factor (default 2)")
        ->type_name("N")
        ->check(kCoverageFactor)
        ->excludes(welch);
    analyze
        ->add_option_function<std::uint64_t>(
            "--mc-seed", [this](const std::uint64_t& seed) { analyze_.mc_seed = seed; },
            "the Monte Carlo's seed (results.json records it; any seed gives the same U)")
        ->type_name("N");
    analyze
        ->add_option("--consistency", analyze_.consistency,
                     "Cv and Cg's formula (default from-reference)")
        ->check(CLI::IsMember({"from-reference", "range"}));
    add_optional(*analyze, "--certificate", analyze_.certificate, "also write the certificate PDF")
        ->type_name("FILE");
    add_text(*analyze, "--instrument-model", analyze_.instrument_model,
             "the certificate's instrument model")
        ->capture_default_str();
    add_text(*analyze, "--instrument-serial", analyze_.instrument_serial,
             "the certificate's instrument serial")
        ->capture_default_str();
    add_text(*analyze, "--operator", analyze_.operator_name, "the certificate's operator")
        ->type_name("NAME")
        ->capture_default_str();
    add_optional(*analyze, "--session-id", analyze_.session_id, "the certificate's session id")
        ->type_name("ID");

    CLI::App* allan = command(
        "allan", "the Allan deviation and noise terms of a static record (static.csv)",
        "Supplementary, outside the specification (IEEE Std 952 Annex C, IEEE Std 647): the\n"
        "overlapping Allan deviation at octave τ with its 68 % interval, and the noise terms by\n"
        "the slope method (Q, N, B, K, R; 'not resolved' where the record lacks the slope).\n"
        "K, counts per degree, comes from --counts-per-deg or the station's gyro.counts_per_deg.",
        kOffline, [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return allan_command(allan_, out, err);
        });
    allan->add_option("FILE", allan_.data, "the static record (t_s,gyro_counts)")
        ->required()
        ->type_name("FILE");
    CLI::Option* allan_k =
        allan
            ->add_option_function<double>(
                "--counts-per-deg", [this](const double& k) { allan_.counts_per_deg = k; },
                "the gyro's counts per degree")
            ->check(CLI::PositiveNumber)
            ->type_name("K");
    add_optional(*allan, "--station", allan_.station,
                 "the station whose gyro.counts_per_deg to use")
        ->type_name("FILE")
        ->excludes(allan_k);
    add_json(*allan, allan_.json, "the analysis as JSON");

    CLI::App* run = command(
        "run", "run a calibration in-process, without the daemon",
        "Writes DIR/raw.csv, results.json, the draft certificate.pdf and certificate.xml (the\n"
        "DCC). A standard past its due date is refused unless --override gives the reason,\n"
        "which the certificate states. Exit 2 only before anything moved.",
        kOffline, [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return run_command(run_, out, err);
        });
    run->add_option("--station", run_.station, "the station file")->required()->type_name("FILE");
    run->add_option("--procedure", run_.procedure, "the procedure file")
        ->required()
        ->type_name("FILE");
    run->add_option("--out", run_.out, "the directory for the outputs")
        ->required()
        ->type_name("DIR");
    add_json(*run, run_.json, "the results object as JSON");
    run->add_flag("--yes", run_.yes, "confirm every operator prompt (a scripted run)");
    add_optional(*run, "--plugins", run_.plugins, "the driver plugins' directory")
        ->type_name("DIR");
    run->add_option("--instrument-model", run_.instrument_model, "the instrument's model")
        ->capture_default_str();
    run->add_option("--instrument-serial", run_.instrument_serial, "the instrument's serial")
        ->capture_default_str();
    run->add_option("--operator", run_.operator_name, "who runs it")
        ->type_name("NAME")
        ->capture_default_str();
    run->add_option("--session-id", run_.session_id, "the session's id (default run-<time>)")
        ->type_name("ID");
    run->add_option("--date", run_.date, "the certificate's date (default today, UTC)")
        ->type_name("YYYY-MM-DD");
    run->add_option("--laboratory", run_.laboratory, "the laboratory file")->type_name("FILE");
    run->add_option("--customer", run_.customer, "the customer's name");
    run->add_option("--customer-address", run_.customer_address, "the customer's address");
    run->add_option("--manufacturer", run_.manufacturer, "the instrument's manufacturer");
    add_optional(*run, "--record-key", run_.station_key,
                 "the station key (.pub) whose fingerprint the certificate states")
        ->type_name("FILE");
    run->add_option("--language", run_.language, "the certificate's language")
        ->check(CLI::IsMember(kLanguages))
        ->capture_default_str();
    add_optional(*run, "--override", run_.override_reason,
                 "run with a standard past its due date, for this reason")
        ->type_name("REASON");
    run->add_option("--recalibration-months", run_.recalibration_months,
                    "a recalibration interval agreed with the customer (the certificate states "
                    "it; none otherwise)")
        ->check(CLI::Range(1, 120))
        ->type_name("N");

    CLI::App* drivers = command(
        "drivers", "list the device driver types the plugins provide, with their parameters", "",
        kOffline, [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return drivers_command(drivers_, out, err);
        });
    add_optional(*drivers, "--plugins", drivers_.plugins, "the driver plugins' directory")
        ->type_name("DIR");

    CLI::App* probe = command(
        "probe", "commission a protocol-file device: each operation once, every exchange printed",
        "Opens DEVICE of the station file with its protocol file (stream-turntable) and runs "
        "identify, init, status, position, a small move and back, and stop, printing what was "
        "sent, what came back and how it parsed. Exit 1 names the first operation whose reply "
        "did not parse, with the bytes. --raw is a line terminal.",
        kOffline, [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return probe_command(probe_, out, err);
        });
    probe->add_option("STATION", probe_.station, "the station file")->required()->type_name("FILE");
    probe->add_option("DEVICE", probe_.device, "the device's role in the station (turntable)")
        ->required();
    probe->add_flag("--raw", probe_.raw, "a line terminal: send lines typed, print the replies");
    probe->add_option("--step-deg", probe_.step_deg, "the small move, there and back (1)")
        ->check(CLI::Range(-10.0, 10.0));
    probe->add_option("--rate-deg-s", probe_.rate_deg_s, "the move's rate (2)")
        ->check(CLI::Range(0.001, 100.0));

    CLI::App* validate = command(
        "validate", "compile a procedure against a station: the plan, its time, every error",
        "A dry run: no device is opened and nothing moves. Exit 2 on any error.", kOffline,
        [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
            return validate_command(validate_, out, err);
        });
    validate->add_option("--station", validate_.station, "the station file")
        ->required()
        ->type_name("FILE");
    validate->add_option("--procedure", validate_.procedure, "the procedure file")
        ->required()
        ->type_name("FILE");
    add_json(*validate, validate_.json, "the plan and its errors as JSON");
    add_optional(*validate, "--plugins", validate_.plugins, "the driver plugins' directory")
        ->type_name("DIR");
}

void Definitions::daemon_commands() {
    // Issue 24 item 5 (docs/operating.md "Before a night"): the daemon's if it answers.
    CLI::App* preflight = command(
        "preflight", "check a station can finish a procedure tonight: one line per check",
        "Standards in date until the planned end, free disk, the clock synchronised, every\n"
        "device answering, the environment now and over clause 6.2's 4 h soak. Asks gyrocald\n"
        "when it answers (its environment history); else checks here. Exit 0 only when all pass.",
        kDaemon, [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return preflight_command(preflight_, options, out, err);
        });
    preflight->add_option("STATION", preflight_.station, "the station's name (or file, --local)")
        ->required();
    preflight
        ->add_option("PROCEDURE", preflight_.procedure,
                     "the procedure, as start takes it (or a file, --local)")
        ->required();
    preflight->add_flag("--local", preflight_.local, "check here, without asking gyrocald");
    add_optional(*preflight, "--plugins", preflight_.plugins,
                 "the driver plugins' directory (--local)")
        ->type_name("DIR");
    preflight
        ->add_option("--out", preflight_.out,
                     "the folder whose disk is checked (--local; default .)")
        ->type_name("DIR");
    add_json(*preflight, preflight_.json, "the checks as JSON");

    CLI::App* start = command(
        "start", "start a session; prints its id alone on the first line of stdout", "", kDaemon,
        [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return start_command(start_, options, out, err);
        });
    control::StartRequest& s = start_.request;
    add_text(*start, "--station", s.station, "the station's name")->required()->type_name("NAME");
    add_text(*start, "--procedure", s.procedure, "the procedure file, as the daemon sees it")
        ->required()
        ->type_name("PATH");
    add_text(*start, "--instrument-model", s.instrument_model, "the instrument's model")
        ->required();
    add_text(*start, "--instrument-serial", s.instrument_serial, "the instrument's serial")
        ->required();
    add_text(*start, "--operator", s.operator_name, "who runs it")->required()->type_name("NAME");
    start->add_flag("--unattended", s.unattended, "no operator at the station");
    add_text(*start, "--manufacturer", s.manufacturer, "the instrument's manufacturer");
    add_text(*start, "--customer", s.customer, "the customer's name");
    add_text(*start, "--customer-address", s.customer_address, "the customer's address");
    start->add_option("--language", s.language, "the certificate's language")
        ->check(CLI::IsMember(kLanguages))
        ->capture_default_str();
    add_optional(*start, "--override", s.override_reason,
                 "run with a standard past its due date, for this reason")
        ->type_name("REASON");
    add_json(*start, start_.json);

    CLI::App* status = command(
        "status", "a session's state, progress, ETA and pending prompt, or every live one's",
        "State, step, run, progress, ETA, readings, suspenders and pending prompt of the\n"
        "session, or of every live session when none is named.",
        kDaemon, [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return status_command(status_, options, out, err);
        });
    add_optional(*status, "SESSION", status_.session, "the session's id (default: every one)")
        ->type_name("ID");
    add_json(*status, status_.json);

    CLI::App* watch =
        command("watch", "a live progress bar until the session ends",
                "Exit 0 when the session finished, 1 when it was aborted or broke.", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return watch_command(watch_, options, out, err);
                });
    add_session(*watch, watch_);

    control_verb("pause", "pause a session at the next run boundary, or now with --immediate");
    control_verb("resume", "resume a paused session at its first unfinished run");
    control_verb("abort", "stop the table and end the session aborted");
    control_verb("confirm", "answer the session's pending operator prompt");
    control_verb("reanalyse",
                 "make a broken or finished session's results and draft certificate again from "
                 "its journal record");

    CLI::App* list =
        command("list", "stations and sessions", "", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return list_command(list_json_, options, out, err);
                });
    add_json(*list, list_json_);

    CLI::App* show =
        command("show", "a session's journal record and events", "", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return show_command(show_, options, out, err);
                });
    add_session(*show, show_.session);
    add_json(*show, show_.json);

    CLI::App* results =
        command("results", "the session's results object (--json: with raw_csv)", "", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return results_command(results_, options, out, err);
                });
    add_session(*results, results_.session);
    add_json(*results, results_.json, "the results object with raw_csv");

    CLI::App* certificate = command(
        "certificate", "the issued certificate (else the draft): its PDF, or with --xml its DCC",
        "", kDaemon, [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return certificate_command(certificate_, options, out, err);
        });
    add_session(*certificate, certificate_.session);
    add_text(*certificate, "--out", certificate_.out, "the file to write")
        ->required()
        ->type_name("FILE");
    certificate->add_flag("--xml", certificate_.xml, "the DCC (XML) instead of the PDF");

    CLI::App* export_verb =
        command("export", "save a session's raw.csv, results.json, certificate.pdf and .xml",
                "A session that has not finished gets raw.csv only, and exit 1.", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return export_command(export_, options, out, err);
                });
    add_session(*export_verb, export_.session);
    add_text(*export_verb, "--out", export_.out, "the directory to write")
        ->required()
        ->type_name("DIR");

    CLI::App* issue = command(
        "issue", "issue the finished session's certificate under the next number",
        "The certificate is frozen under the laboratory's next number, which is printed. A\n"
        "correction (--replaces NUMBER --correction amendment|substitution --reason WHY)\n"
        "replaces the current one.",
        kDaemon, [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return issue_command(issue_, options, out, err);
        });
    add_session(*issue, issue_.session);
    add_text(*issue, "--signatory", issue_.signatory, "who signs the certificate")
        ->required()
        ->type_name("NAME");
    add_optional(*issue, "--operator", issue_.operator_name, "who asks (default the signatory)")
        ->type_name("NAME");
    add_optional(*issue, "--replaces", issue_.replaces,
                 "the certificate number a correction replaces")
        ->type_name("NUMBER");
    add_optional(*issue, "--correction", issue_.correction, "how it replaces it")
        ->check(CLI::IsMember({"amendment", "substitution"}));
    add_optional(*issue, "--reason", issue_.reason, "why")->type_name("WHY");
    add_json(*issue, issue_.json);

    CLI::App* subscribe =
        command("subscribe", "print event lines (JSON) as they come", "", kDaemon,
                [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return subscribe_command(subscribe_, options, out, err);
                });
    add_optional(*subscribe, "SESSION", subscribe_, "the session's id (default: every one)")
        ->type_name("ID");

    CLI::App* verify = command(
        "verify", "recompute the session's hash chain in the journal",
        "Exit 0 when the chain is intact, 1 with the first altered, removed or added row.\n"
        "--journal PATH reads the SQLite file itself (no daemon needed).\n"
        "--dcc FILE verifies a DCC's XML signature instead (no session, no daemon).",
        kDaemon, [this](const ClientOptions& options, std::ostream& out, std::ostream& err) {
            return verify_command(verify_, options, out, err);
        });
    verify->add_option("SESSION", verify_.session, "the session's id (not with --dcc)")
        ->type_name("ID");
    add_optional(*verify, "--dcc", verify_.dcc,
                 "verify this DCC's XML signature instead (certificate.xml; no daemon)")
        ->type_name("FILE");
    add_optional(*verify, "--cert", verify_.cert,
                 "with --dcc: trust only this laboratory certificate (PEM)")
        ->type_name("PEM");
    add_optional(*verify, "--journal", verify_.journal,
                 "read the SQLite journal itself (no daemon)")
        ->type_name("PATH");
    add_optional(*verify, "--public-key", verify_.public_key,
                 "check every signed head with this station public key (PEM; with --journal)")
        ->type_name("FILE");
    add_json(*verify, verify_.json);

    token_commands();
    key_commands();
    // Issue 26: the laboratory's registers, from the archive rather than a daemon.
    records_commands(app_, records_, kOffline, [this](CLI::App* sub, RecordsAction act) {
        actions_.emplace(sub, [act = std::move(act)](const ClientOptions&, std::ostream& out,
                                                     std::ostream& err) { return act(out, err); });
    });
}

// The station key (docs/certificate.md "The records' integrity"), here, no daemon.
void Definitions::key_commands() {
    CLI::App* key =
        app_.add_subcommand("key", "the station key that signs the journal: create, show");
    key->group(kOffline);
    key->footer(
        "create makes an Ed25519 key pair: the private key (mode 0600, never overwritten)\n"
        "and FILE.pub beside it. show prints the fingerprint every certificate carries.");
    key->require_subcommand(1, 1);
    CLI::App* create =
        subcommand(*key, "create", "make the station key pair",
                   [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
                       return key_create_command(key_create_, out, err);
                   });
    add_text(*create, "--out", key_create_.file,
             "the private key's file (default /var/lib/gyrocald/station-key.pem, with --dcc "
             "/var/lib/gyrocald/dcc-key.pem)");
    create->add_flag("--dcc", key_create_.dcc,
                     "the laboratory's DCC key instead: RSA, with a self-signed certificate "
                     "FILE.crt");
    add_text(*create, "--name", key_create_.name, "with --dcc: the certificate's common name")
        ->type_name("NAME");
    CLI::App* show = subcommand(*key, "show", "print the station key's fingerprint",
                                [this](const ClientOptions&, std::ostream& out, std::ostream& err) {
                                    return key_show_command(key_show_, out, err);
                                });
    add_text(*show, "KEY", key_show_.file,
             "the key (or its .pub; default /var/lib/gyrocald/station-key.pem)");
}

void Definitions::control_verb(const std::string& verb, const std::string& description) {
    ControlArgs& a = control_[verb];
    CLI::App* sub =
        command(verb, description, "", kDaemon,
                [this, verb](const ClientOptions& options, std::ostream& out, std::ostream& err) {
                    return control_command(verb, control_.at(verb), options, out, err);
                });
    add_session(*sub, a.session);
    if (verb == "pause") {
        sub->add_flag("--immediate", a.immediate, "stop the table now, not at the run boundary");
    }
    if (verb == "confirm") {
        add_optional(*sub, "--prompt", a.prompt, "the prompt's id")->type_name("ID");
    }
    // The daemon acts only for the session's own operator (docs/operating.md "Talking to the
    // daemon").
    add_text(*sub, "--operator", a.operator_name, "the session's operator")
        ->required()
        ->type_name("NAME");
    add_json(*sub, a.json);
}

const Action* Definitions::action() const {
    const auto parsed = app_.get_subcommands();
    if (parsed.empty()) {
        return nullptr;
    }
    const CLI::App* chosen = parsed.front();
    while (!chosen->get_subcommands().empty()) {  // `token create`: the innermost
        chosen = chosen->get_subcommands().front();
    }
    const auto it = actions_.find(chosen);
    return it == actions_.end() ? nullptr : &it->second;
}

std::string Definitions::usage() const {
    return app_.get_formatter()->make_help(&app_, "gyrocal", CLI::AppFormatMode::Normal);
}

// The command word of args (after the global options and their values), or "".
std::string command_word(std::span<const std::string> args) {
    for (std::size_t i = 0; i < args.size(); ++i) {
        if (args[i] == "--socket" || args[i] == "--timeout") {
            ++i;
        } else if (args[i].rfind("-", 0) != 0) {
            return args[i];
        }
    }
    return {};
}

}  // namespace

std::string default_socket_path() {
    const char* env = std::getenv("GYROCAL_SOCKET");
    return env != nullptr && *env != '\0' ? std::string{env}
                                          : std::string{"/run/gyrocald/gyrocald.sock"};
}

int run(std::span<const std::string> args, std::ostream& out, std::ostream& err) {
    Definitions definitions;
    CLI::App& app = definitions.app();
    std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
    try {
        app.parse(reversed);
    } catch (const CLI::CallForHelp&) {
        print_help(out, app.help());  // the parsed command's help, else the whole usage
        return kExitOk;
    } catch (const CLI::CallForAllHelp&) {
        print_help(out, app.help("", CLI::AppFormatMode::All));
        return kExitOk;
    } catch (const CLI::ParseError& e) {
        const auto parsed = app.get_subcommands();
        if (parsed.empty()) {
            const std::string word = command_word(args);
            if (!word.empty() && app.get_subcommands([&word](const CLI::App* sub) {
                                        return sub->get_name() == word;
                                    })
                                     .empty()) {
                return usage_error(err, "", "unknown command '" + word + "'");
            }
            return usage_error(err, "", e.what());
        }
        // The innermost command parsed names the problem: `token create`.
        CLI::App* chosen = parsed.front();
        std::string name = chosen->get_name();
        while (!chosen->get_subcommands().empty()) {
            chosen = chosen->get_subcommands().front();
            name += " " + chosen->get_name();
        }
        // An unknown argument is the problem to name, even when a required option is missing
        // too (CLI11 checks requirements first).
        const auto extras = chosen->remaining();
        if (!extras.empty() && dynamic_cast<const CLI::ExtrasError*>(&e) == nullptr) {
            return usage_error(err, name,
                               "The following argument was not expected: " + extras.front());
        }
        return usage_error(err, name, e.what());
    }
    if (definitions.version()) {
        out << "gyrocal " << control::current_version().release << "\n";  // project(VERSION)
        return kExitOk;
    }
    const Action* action = definitions.action();
    if (action == nullptr) {
        print_help(err, definitions.usage());
        return kExitBadInput;
    }
    ClientOptions options;
    options.socket_path =
        definitions.socket().empty() ? default_socket_path() : definitions.socket();
    if (!definitions.timeout().empty()) {
        const double seconds = *seconds_of(definitions.timeout());
        options.timeout = std::chrono::milliseconds{
            std::max<long long>(1, static_cast<long long>(seconds * 1000.0))};
    }
    options.err_is_tty = &err == &std::cerr && ::isatty(STDERR_FILENO) != 0;
    try {
        return (*action)(options, out, err);
    } catch (const std::exception& e) {
        err << "gyrocal: internal error: " << e.what() << "\n";
        return kExitFailure;
    }
}

}  // namespace gyrocal::cli
