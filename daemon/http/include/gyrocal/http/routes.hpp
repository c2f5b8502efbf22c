#pragma once
// The console's routes (docs/console.md "Routes"): a request's method and target mapped to the
// control verb behind it, the scope it needs and how its reply is shaped. Pure, so the table is
// tested and fuzzed apart from any socket.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "gyrocal/http/backend.hpp"

namespace gyrocal::http {

enum class Shape {
    healthz,    // {"ok":true}, no token
    dashboard,  // the static page, no token
    json,       // the verb's reply, its id removed
    stations,   // `list`: its stations
    sessions,   // `list`: its sessions
    raw_csv,    // `results`: its raw_csv as text/csv
    pdf,        // `certificate`: its pdf_base64 decoded
    xml,        // `certificate` {format: xml}: its xml
    events,     // Server-Sent Events
    metrics,    // Prometheus text
    whoami,     // the token's name, scope and operator: what the page may offer (issue 25)
};

struct Route {
    Shape shape = Shape::json;
    std::optional<Scope> need;           // none: no token asked
    std::string verb;                    // the control verb, when there is one
    std::optional<std::string> session;  // from the path, or the events' ?session=
    bool post = false;                   // its body (a JSON object) gives the verb's fields
    unsigned success = 200;              // 201 for start
    // GET /api/v1/sessions?…: the past sessions' filters and paging as the list verb's fields
    // (issue 25 item 4), decoded; numbers (offset, limit) are sent as numbers.
    std::vector<std::pair<std::string, std::string>> params;
};

struct RouteError {
    unsigned status = 404;  // 404 no such path, 405 not with that method, 400 a bad target
    std::string message;
};

std::variant<Route, RouteError> route(std::string_view method, std::string_view target);

// The control-API request line for `route`: `body` (a JSON object, or empty) with the path's
// session, the verb, and the principal's operator added. A body that is not an object, nests
// deeper than 64, or names `verb`, `id`, `session` or `operator` itself is refused: nullopt,
// with the reason in `why`.
std::optional<std::string> request_line(const Route& route, std::string_view body,
                                        const Principal& who, std::string& why);

// The HTTP status for a control-API error code.
unsigned status_for(std::string_view error_code);

// `%41` → `A`: a path segment or query value decoded; nullopt on a bad escape or a NUL.
std::optional<std::string> percent_decode(std::string_view text);

}  // namespace gyrocal::http
