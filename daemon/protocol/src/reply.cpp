#include "gyrocal/control/reply.hpp"

#include <initializer_list>

namespace gyrocal::control {

namespace {

void append_fields(Json& out, const Json& fields, std::initializer_list<const char*> reserved) {
    if (!fields.is_object()) {
        return;
    }
    for (const auto& [key, value] : fields.items()) {
        bool taken = false;
        for (const char* name : reserved) {
            taken = taken || key == name;
        }
        if (!taken) {
            out[key] = value;
        }
    }
}

}  // namespace

std::string encode_ok(const Json& id, const Json& body) {
    Json out = Json::object();
    out["id"] = id;
    out["ok"] = true;
    append_fields(out, body, {"id", "ok"});
    return to_line(out);
}

std::string encode_error(const Json& id, ErrorCode code, std::string_view message) {
    Json out = Json::object();
    out["id"] = id;
    out["ok"] = false;
    Json error = Json::object();
    error["code"] = to_string(code);
    error["message"] = message;
    out["error"] = std::move(error);
    return to_line(out);
}

std::string encode_error(const RequestError& error) {
    return encode_error(error.id, error.code, error.message);
}

std::string encode_oversized(std::size_t limit) {
    return encode_error(Json{}, ErrorCode::oversized,
                        "request line exceeds " + std::to_string(limit) +
                            " bytes; it is discarded up to its newline");
}

std::string encode_event(std::string_view session, std::string_view kind, const Json& fields) {
    Json out = Json::object();
    out["class"] = "EVENT";
    out["session"] = session;
    out["kind"] = kind;
    append_fields(out, fields, {"class", "session", "kind"});
    return to_line(out);
}

}  // namespace gyrocal::control
