// `gyrocal token create | list | revoke`: the web console's bearer tokens, made and revoked by
// the daemon over its socket (docs/console.md "Tokens"): membership of group `gyrocal` is what lets
// one.

#include <iomanip>
#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"

namespace gyrocal::cli {

using control::Json;

int token_create_command(const TokenArgs& a, const ClientOptions& options, std::ostream& out,
                         std::ostream& err) {
    Json body;
    if (const int code =
            call(options, control::TokenCreateRequest{a.name, a.scope, a.operator_name}, body, err);
        code != kExitOk) {
        return code;
    }
    // The token alone on stdout, for `token=$(gyrocal token create ...)`; the daemon keeps only
    // its hash, so this is the one time anyone sees it.
    out << text_of(body.value("token", Json{})) << "\n";
    err << "gyrocal: token '" << text_of(body.value("name", Json{})) << "' (scope "
        << text_of(body.value("scope", Json{})) << ", operator '"
        << text_of(body.value("operator", Json{}))
        << "') created; it is shown once: the daemon keeps only its hash\n";
    return kExitOk;
}

int token_list_command(bool json, const ClientOptions& options, std::ostream& out,
                       std::ostream& err) {
    Json body;
    if (const int code = call(options, control::TokenListRequest{}, body, err); code != kExitOk) {
        return code;
    }
    if (json) {
        out << body.dump(2) << "\n";
        return kExitOk;
    }
    const Json tokens = body.value("tokens", Json::array());
    if (!tokens.is_array() || tokens.empty()) {
        out << "no tokens\n";
        return kExitOk;
    }
    for (const auto& t : tokens) {
        const auto get = [&t](const char* key) {
            return t.is_object() ? text_of(t.value(key, Json{})) : std::string{"-"};
        };
        out << std::left << std::setw(24) << get("name") << " " << std::setw(8) << get("scope")
            << " id " << get("id") << "  operator " << get("operator") << "  created "
            << get("created_at") << "\n";
    }
    return kExitOk;
}

int token_revoke_command(const std::string& name, const ClientOptions& options, std::ostream& out,
                         std::ostream& err) {
    Json body;
    if (const int code = call(options, control::TokenRevokeRequest{name}, body, err);
        code != kExitOk) {
        return code;
    }
    out << "token '" << text_of(body.value("name", Json{}))
        << "' revoked: it is refused from the next request on\n";
    return kExitOk;
}

}  // namespace gyrocal::cli
