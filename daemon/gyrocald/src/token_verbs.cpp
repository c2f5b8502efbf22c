#include "token_verbs.hpp"

#include <spdlog/spdlog.h>

#include "gyrocal/control/reply.hpp"
#include "gyrocal/control/text.hpp"

namespace gyrocal::daemon {

namespace {

using control::ErrorCode;
using control::Json;

// The store's error codes (token_store.hpp) as the control API's.
ErrorCode code_of(Errc code) {
    switch (code) {
        case Errc::invalid_argument:
            return ErrorCode::bad_request;
        case Errc::invalid_state:
            return ErrorCode::invalid_state;
        default:
            return ErrorCode::internal;
    }
}

Json record_json(const tokens::TokenRecord& t) {
    return Json{{"id", t.id},
                {"name", t.name},
                {"scope", std::string{tokens::to_string(t.scope)}},
                {"operator", t.operator_name},
                {"created_at", t.created_at}};
}

}  // namespace

// Why `operator_name` may not hold an `issue` token, in plain words, or nothing when it may.
std::optional<std::string> not_a_signatory(const std::string& operator_name,
                                           const std::optional<station::Laboratory>& lab) {
    if (!lab) {
        return "an issue token is for one of the laboratory's signatories, and this daemon has "
               "no laboratory file (gyrocald.yaml `laboratory:`)";
    }
    if (lab->signatory(operator_name)) {
        return std::nullopt;
    }
    std::string names;
    for (const auto& s : lab->signatories) {
        names += (names.empty() ? "" : ", ") + s.name;
    }
    return "an issue token is for one of the laboratory's signatories, and '" +
           control::printable(operator_name) + "' is not one in " + lab->file +
           " (signatories: " + (names.empty() ? "none" : names) +
           "); give --operator the signatory's name as written there";
}

std::string token_create(tokens::TokenStore& store, const Json& id,
                         const control::TokenCreateRequest& r, const std::string& peer,
                         const std::optional<station::Laboratory>& lab) {
    const auto scope = tokens::parse_scope(r.scope);
    if (!scope) {  // the decoder refuses any other scope already
        return control::encode_error(
            id, ErrorCode::bad_request,
            "field \"scope\" must be \"view\", \"control\", \"admin\" or \"issue\"");
    }
    if (*scope == tokens::Scope::issue) {
        // The operator is the name when none is given, as the store has it.
        if (auto why = not_a_signatory(r.operator_name.value_or(r.name), lab)) {
            spdlog::warn("issue token '{}' not created for {}: {}", control::printable(r.name),
                         peer, *why);
            return control::encode_error(id, ErrorCode::forbidden, *why);
        }
    }
    auto made = store.create(r.name, *scope, r.operator_name.value_or(""));
    if (!made) {
        spdlog::warn("token '{}' not created for {}: {}", control::printable(r.name), peer,
                     made.error().message);
        return control::encode_error(id, code_of(made.error().code), made.error().message);
    }
    const auto& [record, token] = made.value();
    spdlog::info("token '{}' (id {}, scope {}, operator '{}') created by {}",
                 control::printable(record.name), record.id, tokens::to_string(record.scope),
                 control::printable(record.operator_name), peer);
    return control::encode_ok(id, {{"token", token},
                                   {"name", record.name},
                                   {"scope", std::string{tokens::to_string(record.scope)}},
                                   {"operator", record.operator_name},
                                   {"created_at", record.created_at}});
}

std::string token_list(const tokens::TokenStore& store, const Json& id) {
    Json list = Json::array();
    for (const auto& t : store.list()) {
        list.push_back(record_json(t));
    }
    return control::encode_ok(id, {{"tokens", std::move(list)}});
}

std::string token_revoke(tokens::TokenStore& store, const Json& id,
                         const control::TokenRevokeRequest& r, const std::string& peer) {
    const auto record = store.find(r.name);
    if (!record) {
        return control::encode_error(id, ErrorCode::not_found,
                                     "no token named '" + control::printable(r.name) + "'");
    }
    if (auto done = store.revoke(r.name); !done) {
        spdlog::error("token '{}' not revoked: {}", control::printable(r.name),
                      done.error().message);
        return control::encode_error(id, code_of(done.error().code), done.error().message);
    }
    spdlog::info("token '{}' (id {}) revoked by {}", control::printable(r.name), record->id, peer);
    return control::encode_ok(id, {{"name", r.name}});
}

}  // namespace gyrocal::daemon
