// What every client verb shares: argument parsing, connecting, one request and its exit code,
// and the formatting of durations and values.

#include <cmath>
#include <cstdio>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/control/text.hpp"

namespace gyrocal::cli {

using control::Json;

namespace {

const char* usage_of(const std::string& verb) {
    static const std::map<std::string, const char*> kUsage{
        {"start",
         "gyrocal start --station NAME --procedure PATH --instrument-model M "
         "--instrument-serial S --operator O [--unattended] [--manufacturer M] [--customer C] "
         "[--customer-address A] [--language zh-en|zh|en] [--override REASON] [--json]"},
        {"issue",
         "gyrocal issue SESSION --signatory NAME [--operator O] [--replaces NUMBER "
         "--correction amendment|substitution --reason WHY] [--json]"},
        {"status", "gyrocal status [SESSION] [--json]"},
        {"watch", "gyrocal watch SESSION"},
        {"pause", "gyrocal pause SESSION [--immediate] [--operator O] [--json]"},
        {"resume", "gyrocal resume SESSION [--operator O] [--json]"},
        {"abort", "gyrocal abort SESSION [--operator O] [--json]"},
        {"confirm", "gyrocal confirm SESSION [--prompt ID] [--operator O] [--json]"},
        {"list", "gyrocal list [--json]"},
        {"show", "gyrocal show SESSION [--json]"},
        {"results", "gyrocal results SESSION [--json]"},
        {"certificate", "gyrocal certificate SESSION --out FILE [--xml]"},
        {"export", "gyrocal export SESSION --out DIR"},
        {"subscribe", "gyrocal subscribe [SESSION]"},
        {"verify", "gyrocal verify [--journal PATH] SESSION [--json]"},
    };
    const auto it = kUsage.find(verb);
    return it == kUsage.end() ? "gyrocal help" : it->second;
}

}  // namespace

std::optional<std::string> VerbArgs::value(const std::string& name) const {
    const auto it = values.find(name);
    return it == values.end() ? std::nullopt : std::optional<std::string>{it->second};
}

std::optional<std::string> parse_verb_args(std::span<const std::string> args,
                                           const std::set<std::string>& with_value,
                                           const std::set<std::string>& flags,
                                           std::size_t max_positional, VerbArgs& parsed) {
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        if (with_value.count(arg) != 0) {
            if (i + 1 >= args.size() || args[i + 1].empty()) {
                return arg + " needs a value";
            }
            parsed.values[arg] = args[++i];
        } else if (flags.count(arg) != 0) {
            parsed.flags.insert(arg);
        } else if (arg.size() > 1 && arg.front() == '-') {
            return "unknown option '" + arg + "'";
        } else if (parsed.positional.size() < max_positional) {
            parsed.positional.push_back(arg);
        } else {
            return "unexpected argument '" + arg + "'";
        }
    }
    return std::nullopt;
}

int usage_error(std::ostream& err, const std::string& verb, const std::string& problem) {
    err << "gyrocal " << verb << ": " << problem << "\nusage: " << usage_of(verb) << "\n";
    return kExitBadInput;
}

std::unique_ptr<ClientConnection> connect(const ClientOptions& options, std::ostream& err) {
    ConnectOptions connect_options;
    connect_options.socket_path = options.socket_path;
    connect_options.connect_timeout = options.timeout;
    connect_options.read_timeout = options.timeout;
    auto connection = ClientConnection::open(connect_options);
    if (!connection) {
        err << "gyrocal: " << connection.error().message << "\n";
        return nullptr;
    }
    return std::move(connection).value();
}

int exit_code_for(const std::string& error_code) {
    if (error_code == "bad_request" || error_code == "unknown_verb" || error_code == "oversized") {
        return kExitBadInput;
    }
    return kExitFailure;
}

int exchange(ClientConnection& connection, const control::Command& command, Json& body,
             std::ostream& err, std::vector<Json>* events) {
    auto reply = connection.request(command, events);
    if (!reply) {
        err << "gyrocal: " << reply.error().message << "\n";
        return kExitFailure;
    }
    const Json& message = reply.value();
    if (message.value("ok", false) != true) {
        const Json error = message.value("error", Json::object());
        const std::string code = error.is_object() ? error.value("code", "internal") : "internal";
        const std::string text =
            error.is_object() ? error.value("message", "(no message)") : "(no message)";
        err << "gyrocal: " << control::to_string(control::verb_of(command)) << " refused (" << code
            << "): " << text << "\n";
        return exit_code_for(code);
    }
    body = Json::object();
    for (const auto& [key, value] : message.items()) {
        if (key != "id" && key != "ok") {
            body[key] = value;
        }
    }
    return kExitOk;
}

int call(const ClientOptions& options, const control::Command& command, Json& body,
         std::ostream& err) {
    auto connection = connect(options, err);
    if (!connection) {
        return kExitUnreachable;
    }
    return exchange(*connection, command, body, err);
}

std::string format_hms(double seconds) {
    if (!std::isfinite(seconds)) {
        return "-";
    }
    const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%lld:%02lld:%02lld", total / 3600, (total / 60) % 60,
                  total % 60);
    return buffer;
}

std::string format_hms(const Json& seconds) {
    return seconds.is_number() ? format_hms(seconds.get<double>()) : std::string{"-"};
}

std::string text_of(const Json& value) {
    if (value.is_null()) {
        return "-";
    }
    if (value.is_string()) {
        // What the daemon holds came from clients and files: no raw ESC or line break reaches
        // the operator's terminal (issue 14.8).
        return control::printable(value.get<std::string>());
    }
    return value.dump();
}

std::string run_of(const Json& index, const Json& count) {
    const std::string n = count.is_number_integer() ? count.dump() : std::string{"?"};
    if (!index.is_number_integer()) {
        return "-/" + n;
    }
    return std::to_string(index.get<long long>() + 1) + "/" + n;
}

bool is_final_state(const std::string& state) {
    return state == "finished" || state == "aborted" || state == "broken";
}

}  // namespace gyrocal::cli
