#pragma once
// Replies and events of the control API, one JSON object per line.
//
//   success  {"id":<the request's id>,"ok":true,<the verb's fields>}
//   error    {"id":<the request's id, or null>,"ok":false,
//             "error":{"code":"bad_request|unknown_verb|oversized|busy|not_found|
//                              invalid_state|forbidden|internal","message":"…"}}
//   event    {"class":"EVENT","session":"<id>","kind":"<kind>",<the event's fields>}
//
// Replies have no "class" and events have no "ok", so a subscriber tells them apart by key.

#include <string>
#include <string_view>

#include "gyrocal/control/request.hpp"
#include "gyrocal/control/wire.hpp"

namespace gyrocal::control {

// `body`'s fields follow "id" and "ok"; a body field named "id" or "ok" is ignored.
std::string encode_ok(const Json& id, const Json& body = Json::object());
std::string encode_error(const Json& id, ErrorCode code, std::string_view message);
std::string encode_error(const RequestError& error);
// The reply to an oversized line: its id cannot be known, so it is null.
std::string encode_oversized(std::size_t limit);
std::string encode_event(std::string_view session, std::string_view kind,
                         const Json& fields = Json::object());

}  // namespace gyrocal::control
