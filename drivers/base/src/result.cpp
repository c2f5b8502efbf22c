#include "gyrocal/api/result.hpp"

namespace gyrocal {

std::string_view to_string(Errc code) {
    switch (code) {
        case Errc::timeout:
            return "timeout";
        case Errc::io:
            return "io";
        case Errc::protocol:
            return "protocol";
        case Errc::invalid_state:
            return "invalid_state";
        case Errc::not_supported:
            return "not_supported";
        case Errc::fault:
            return "fault";
        case Errc::interrupted:
            return "interrupted";
        case Errc::invalid_argument:
            return "invalid_argument";
    }
    return "unknown";
}

std::string Error::describe() const {
    std::string text{to_string(code)};
    if (!message.empty()) {
        text += ": ";
        text += message;
    }
    return text;
}

}  // namespace gyrocal
