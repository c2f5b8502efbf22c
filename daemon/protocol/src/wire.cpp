#include "gyrocal/control/wire.hpp"

namespace gyrocal::control {

std::string_view to_string(ErrorCode code) {
    switch (code) {
        case ErrorCode::bad_request:
            return "bad_request";
        case ErrorCode::unknown_verb:
            return "unknown_verb";
        case ErrorCode::oversized:
            return "oversized";
        case ErrorCode::busy:
            return "busy";
        case ErrorCode::not_found:
            return "not_found";
        case ErrorCode::invalid_state:
            return "invalid_state";
        case ErrorCode::forbidden:
            return "forbidden";
        case ErrorCode::internal:
            return "internal";
    }
    return "internal";
}

std::string_view describe_type(const Json& value) {
    switch (value.type()) {
        case Json::value_t::null:
            return "null";
        case Json::value_t::object:
            return "an object";
        case Json::value_t::array:
            return "an array";
        case Json::value_t::string:
            return "a string";
        case Json::value_t::boolean:
            return "a boolean";
        case Json::value_t::number_integer:
        case Json::value_t::number_unsigned:
        case Json::value_t::number_float:
            return "a number";
        case Json::value_t::binary:
            return "binary data";
        case Json::value_t::discarded:
            return "nothing";
    }
    return "nothing";
}

std::string to_line(const Json& message) {
    std::string line = message.dump(-1, ' ', false, Json::error_handler_t::replace);
    line += '\n';
    return line;
}

}  // namespace gyrocal::control
