#pragma once
// Vocabulary of the control API's wire: the JSON type every message is built from, and the
// error codes a reply may carry.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace gyrocal::control {

// Insertion-ordered, so a reply reads {"id":…,"ok":…,…} in the order it was built.
using Json = nlohmann::ordered_json;

// The "code" of an error reply. The wire spelling is to_string()'s.
enum class ErrorCode {
    bad_request,    // malformed JSON, not an object, a missing, unknown or wrongly-typed field
    unknown_verb,   // "verb" names no request
    oversized,      // the line exceeds the size limit; the rest of it is discarded
    busy,           // the station already runs a session
    not_found,      // no such session, station, procedure or prompt
    invalid_state,  // the request does not fit the session's state (e.g. confirm, no prompt)
    forbidden,      // the session belongs to another client
    internal,       // the daemon failed; the request may be retried
};

std::string_view to_string(ErrorCode code);

// "a string", "an object", "null": a JSON value's type, for messages.
std::string_view describe_type(const Json& value);

// One wire line: compact JSON and a terminating '\n'. Invalid UTF-8 in strings is replaced
// (U+FFFD), never thrown.
std::string to_line(const Json& message);

}  // namespace gyrocal::control
