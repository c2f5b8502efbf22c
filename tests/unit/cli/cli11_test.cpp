// Every command's --help and usage errors (issue 15): help on stdout and exit 0; an unknown
// option, a missing required one or a bad value is one line naming it, a hint to the
// command's help, and exit 2, with nothing on stdout. No daemon is needed: a usage error is
// found before anything connects.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "cli_outcome.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

using test::gyrocal;
using test::Outcome;

// Every command, and one option each takes (from docs/operating.md "The command line" and the old
// usage text).
struct CommandOption {
    const char* command;
    const char* option;
};
const std::vector<CommandOption> kCommands{
    {"analyze", "--consistency"}, {"allan", "--counts-per-deg"},
    {"run", "--procedure"},       {"drivers", "--plugins"},
    {"validate", "--station"},    {"start", "--unattended"},
    {"status", "--json"},         {"watch", "SESSION"},
    {"pause", "--immediate"},     {"resume", "--operator"},
    {"abort", "--operator"},      {"confirm", "--prompt"},
    {"list", "--json"},           {"show", "--json"},
    {"results", "--json"},        {"certificate", "--xml"},
    {"export", "--out"},          {"subscribe", "SESSION"},
    {"verify", "--journal"},      {"issue", "--signatory"},
    {"help", "COMMAND"},          {"version", "--help"},
    {"preflight", "--local"},
};

TEST(Cli11, EveryCommandHasHelp) {
    for (const auto& [command, option] : kCommands) {
        const Outcome o = gyrocal({command, "--help"});
        EXPECT_EQ(o.code, kExitOk) << command << ": " << o.err;
        EXPECT_THAT(o.out, HasSubstr(std::string{"gyrocal "} + command)) << command;
        EXPECT_THAT(o.out, HasSubstr(option)) << command;
        EXPECT_TRUE(o.err.empty()) << command << ": " << o.err;
        // -h too, and --help wherever it stands among the command's arguments.
        EXPECT_EQ(gyrocal({command, "-h"}).code, kExitOk) << command;
        EXPECT_EQ(gyrocal({command, "s-1", "--help"}).code, kExitOk) << command;
    }
}

// Issue 26: the registers' commands, one level down; their usage errors need no database.
TEST(Cli11, RecordsCommands) {
    const Outcome help = gyrocal({"records", "certificates", "--help"});
    EXPECT_EQ(help.code, kExitOk) << help.err;
    for (const char* option : {"--serial", "--write-pdf", "--write-dcc", "--version", "--since",
                               "--database", "--json"}) {
        EXPECT_THAT(help.out, HasSubstr(option));
    }
    const Outcome no_serial = gyrocal({"records", "instrument"});
    EXPECT_EQ(no_serial.code, kExitBadInput);
    EXPECT_THAT(no_serial.err, StartsWith("gyrocal records instrument: "));
    const Outcome bad_date = gyrocal({"records", "standards", "--due-before", "1 March"});
    EXPECT_EQ(bad_date.code, kExitBadInput);
    EXPECT_THAT(bad_date.err, HasSubstr("expected a date YYYY-MM-DD, got '1 March'"));
    const Outcome lone_version = gyrocal({"records", "certificates", "--version", "2"});
    EXPECT_EQ(lone_version.code, kExitBadInput);
    EXPECT_THAT(lone_version.err, HasSubstr("--version needs --write-pdf or --write-dcc"));
}

TEST(Cli11, EveryCommandNamesAnUnknownOption) {
    for (const auto& [command, option] : kCommands) {
        const Outcome o = gyrocal({command, "--no-such-option"});
        EXPECT_EQ(o.code, kExitBadInput) << command;
        EXPECT_TRUE(o.out.empty()) << command;
        EXPECT_THAT(o.err, StartsWith(std::string{"gyrocal "} + command + ": ")) << command;
        EXPECT_THAT(o.err, HasSubstr("--no-such-option")) << command;
        EXPECT_THAT(o.err, HasSubstr(std::string{"see 'gyrocal "} + command + " --help'"))
            << command;
    }
}

TEST(Cli11, UsageErrorIsOneLineAndAHint) {
    const Outcome o = gyrocal({"run", "--station", "s.yaml", "--procedure", "p.yaml"});
    EXPECT_EQ(o.code, kExitBadInput);
    EXPECT_EQ(o.err, "gyrocal run: --out is required\nsee 'gyrocal run --help'\n");
    EXPECT_TRUE(o.out.empty());
}

TEST(Cli11, BadValuesAreUsageErrorsNamingTheOption) {
    const auto expect = [](const std::vector<std::string>& args, const std::string& text) {
        const Outcome o = gyrocal(args);
        EXPECT_EQ(o.code, kExitBadInput) << text;
        EXPECT_THAT(o.err, HasSubstr(text));
        EXPECT_TRUE(o.out.empty()) << text;
    };
    expect({"run", "--station", "s", "--procedure", "p", "--out", "o", "--language", "fr"},
           "gyrocal run: --language: fr not in");
    expect({"start", "--station", "sim", "--procedure", "p", "--instrument-model", "m",
            "--instrument-serial", "n", "--operator", "o", "--language", "de"},
           "gyrocal start: --language: de not in");
    expect({"issue", "s-1", "--signatory", "S", "--correction", "erasure"},
           "gyrocal issue: --correction: erasure not in");
    expect({"issue", "s-1"}, "gyrocal issue: --signatory is required");
    expect({"watch"}, "gyrocal watch: SESSION is required");
    expect({"watch", "s-1", "s-2"}, "gyrocal watch: The following argument was not expected: s-2");
    // A second command word is an extra argument, not a second command.
    expect({"show", "s-1", "list"}, "gyrocal show: The following argument was not expected: list");
    expect({"--timeout", "0", "list"}, "--timeout: needs a number of seconds in (0, 86400]");
    expect({"--socket", "", "list"}, "--socket: needs a value");
    expect({"run", "--station", "s", "--procedure", "p", "--out", "o", "--override", ""},
           "gyrocal run: --override: needs a value");
    expect({"run", "--station", "s", "--procedure", "p", "--out", "o", "--date", "1/2/2026"},
           "gyrocal run: --date 1/2/2026: expected a date YYYY-MM-DD");
    expect({"help", "calibrate"}, "gyrocal help: unknown command 'calibrate'");
    expect({"calibrate"}, "gyrocal: unknown command 'calibrate'");
}

TEST(Cli11, WholeUsageListsTheCommands) {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--help"}, std::vector<std::string>{"help"},
          std::vector<std::string>{"-h"}}) {
        const Outcome o = gyrocal(args);
        EXPECT_EQ(o.code, kExitOk) << args.front();
        EXPECT_THAT(o.out, HasSubstr("--socket"));
        EXPECT_THAT(o.out, HasSubstr("--timeout"));
        EXPECT_THAT(o.out, HasSubstr("exit codes"));
        for (const auto& [command, option] : kCommands) {
            EXPECT_THAT(o.out, HasSubstr(std::string{"  "} + command + " ")) << command;
        }
        EXPECT_THAT(o.out, Not(HasSubstr("completion"))) << "a hidden command";
    }
    // No command: the usage, on stderr, and exit 2.
    const Outcome none = gyrocal({});
    EXPECT_EQ(none.code, kExitBadInput);
    EXPECT_TRUE(none.out.empty());
    EXPECT_THAT(none.err, HasSubstr("Daemon commands"));
    // `help COMMAND` is that command's help.
    const Outcome help_run = gyrocal({"help", "run"});
    EXPECT_EQ(help_run.code, kExitOk);
    EXPECT_THAT(help_run.out, HasSubstr("gyrocal run"));
    EXPECT_THAT(help_run.out, HasSubstr("--station"));
}

TEST(Cli11, VersionFlagAndCommandAgree) {
    const Outcome flag = gyrocal({"--version"});
    const Outcome command = gyrocal({"version"});
    EXPECT_EQ(flag.code, kExitOk);
    EXPECT_EQ(command.code, kExitOk);
    EXPECT_THAT(flag.out, StartsWith("gyrocal "));
    EXPECT_EQ(flag.out, command.out);
}

TEST(Cli11, CompletionScriptCoversTheCommands) {
    const Outcome o = gyrocal({"completion", "bash"});
    EXPECT_EQ(o.code, kExitOk) << o.err;
    EXPECT_THAT(o.out, HasSubstr("complete -F _gyrocal gyrocal"));
    for (const auto& [command, option] : kCommands) {
        EXPECT_THAT(o.out, HasSubstr(std::string{"        "} + command + ")")) << command;
    }
    EXPECT_EQ(gyrocal({"completion", "zsh"}).code, kExitBadInput);
}

}  // namespace
}  // namespace gyrocal::cli
