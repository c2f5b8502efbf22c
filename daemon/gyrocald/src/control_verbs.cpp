// The commands to a live session: pause, resume, abort, confirm (docs/control-api.md "Control API"). Each is
// its operator's; a session that is not live answers with its journalled state.

#include "gyrocal/control/reply.hpp"
#include "verbs.hpp"

namespace gyrocal::daemon {

using control::ErrorCode;
using control::Json;

session::Session* live_session(const journal::Journal& journal, const SessionRegistry& sessions,
                               const Json& id, const std::string& session, const std::string& by,
                               std::string& reply) {
    session::Session* s = sessions.find(session);
    if (s == nullptr || s->done()) {
        auto rec = journal.session(session);
        if (rec) {
            std::string why = rec.value().state_reason;
            const auto state = sessions.shown_state(session, rec.value().state, &why);
            reply = control::encode_error(id, ErrorCode::invalid_state,
                                          "session " + session + " is " +
                                              std::string{journal::to_string(state)} +
                                              (why.empty() ? "" : ": " + why));
        } else {
            reply = control::encode_error(id, ErrorCode::not_found, "no session '" + session + "'");
        }
        return nullptr;
    }
    if (by != s->operator_name()) {
        reply = control::encode_error(id, ErrorCode::forbidden,
                                      "session " + session + " belongs to operator '" +
                                          s->operator_name() + "', not '" + by + "'");
        return nullptr;
    }
    return s;
}

namespace {

// The command `act` on the live session of `r`, its state in the reply; `body` gains what the
// command adds. A refusal is the session's own words.
template <class R, class Act>
std::string on_live(const journal::Journal& journal, const SessionRegistry& sessions,
                    const Json& id, const R& r, Json body, Act&& act) {
    std::string reply;
    session::Session* s = live_session(journal, sessions, id, r.session, r.operator_name, reply);
    if (s == nullptr) {
        return reply;
    }
    if (const std::optional<session::Refusal> refusal = act(*s)) {
        return control::encode_error(id,
                                     refusal->kind == session::Refusal::Kind::not_found
                                         ? ErrorCode::not_found
                                         : ErrorCode::invalid_state,
                                     refusal->message);
    }
    body["state"] = journal::to_string(s->state());
    return control::encode_ok(id, body);
}

}  // namespace

std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const Json& id, const control::PauseRequest& r) {
    return on_live(journal, sessions, id, r,
                   Json{{"session", r.session}, {"deferred", !r.immediate}},
                   [&](session::Session& s) { return s.pause(r.immediate); });
}

std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const Json& id, const control::ResumeRequest& r) {
    return on_live(journal, sessions, id, r, Json{{"session", r.session}},
                   [](session::Session& s) { return s.resume(); });
}

std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const Json& id, const control::AbortRequest& r) {
    return on_live(journal, sessions, id, r, Json{{"session", r.session}},
                   [&](session::Session& s) { return s.abort("operator " + r.operator_name); });
}

std::string command_verb(const journal::Journal& journal, const SessionRegistry& sessions,
                         const Json& id, const control::ConfirmRequest& r) {
    return on_live(journal, sessions, id, r, Json{{"session", r.session}},
                   [&](session::Session& s) { return s.confirm(r.prompt_id); });
}

}  // namespace gyrocal::daemon
