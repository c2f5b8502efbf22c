// What every command shares, its usage errors; and what every client verb shares: connecting,
// one request and its exit code, and the formatting of durations and values.

#include <cmath>
#include <cstdio>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/control/text.hpp"

namespace gyrocal::cli {

using control::Json;

int usage_error(std::ostream& err, const std::string& command, const std::string& problem) {
    const std::string name = command.empty() ? "gyrocal" : "gyrocal " + command;
    err << name << ": " << problem << "\nsee '" << name << " --help'\n";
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
