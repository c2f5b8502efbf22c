#include "gyrocal/http/routes.hpp"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <vector>

#include "gyrocal/api/hex.hpp"

namespace gyrocal::http {

namespace {

using Json = nlohmann::json;

// The control API's own limit on a request's nesting (docs/control-api.md "Control API").
inline constexpr int kMaxDepth = 64;

std::vector<std::string_view> split_path(std::string_view path) {
    std::vector<std::string_view> parts;
    std::size_t i = 1;  // past the leading '/'
    while (i <= path.size()) {
        const std::size_t j = std::min(path.find('/', i), path.size());
        parts.push_back(path.substr(i, j - i));
        i = j + 1;
    }
    return parts;
}

RouteError not_found(std::string_view path) {
    return {404, "no route " + std::string{path} + " (docs/console.md \"Routes\")"};
}

// The past sessions' query keys (docs/console.md "Routes") and the list verb's field each is.
struct ListParam {
    std::string_view key;
    std::string_view field;
};
constexpr std::array<ListParam, 7> kListParams{{{"state", "state"},
                                                {"station", "station"},
                                                {"serial", "instrument_serial"},
                                                {"customer", "customer"},
                                                {"date", "date"},
                                                {"offset", "offset"},
                                                {"limit", "limit"}}};

// `a=1&b=x%20y` as the list verb's fields; an error for an unknown key, a key twice or a bad
// escape. '+' is a space, as a form sends it.
std::variant<std::vector<std::pair<std::string, std::string>>, RouteError> list_params(
    std::string_view query) {
    std::vector<std::pair<std::string, std::string>> out;
    std::size_t i = 0;
    while (i <= query.size()) {
        const std::size_t j = std::min(query.find('&', i), query.size());
        const std::string_view pair = query.substr(i, j - i);
        i = j + 1;
        if (pair.empty()) {
            continue;
        }
        const std::size_t eq = pair.find('=');
        const std::string_view key = pair.substr(0, eq);
        std::string raw{eq == std::string_view::npos ? "" : pair.substr(eq + 1)};
        std::replace(raw.begin(), raw.end(), '+', ' ');
        const auto* p = std::find_if(kListParams.begin(), kListParams.end(),
                                     [&](const ListParam& x) { return x.key == key; });
        if (p == kListParams.end()) {
            return RouteError{400,
                              "sessions takes state, station, serial, customer, date, "
                              "offset and limit, not '" +
                                  std::string{key.substr(0, 64)} + "'"};
        }
        auto value = percent_decode(raw);
        if (!value) {
            return RouteError{400, "a bad percent escape in " + std::string{key}};
        }
        if (value->empty()) {
            continue;  // an empty filter field is no filter
        }
        for (const auto& [f, v] : out) {
            if (f == p->field) {
                return RouteError{400, std::string{key} + " is given twice"};
            }
        }
        out.emplace_back(std::string{p->field}, std::move(*value));
    }
    return out;
}

RouteError wrong_method(std::string_view method, std::string_view path, std::string_view allowed) {
    return {405,
            std::string{path} + " takes " + std::string{allowed} + ", not " + std::string{method}};
}

}  // namespace

std::optional<std::string> percent_decode(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '%') {
            out += text[i];
            continue;
        }
        if (i + 2 >= text.size()) {
            return std::nullopt;  // '%' with fewer than two digits after it
        }
        const auto hi = hex_digit_value(text[i + 1]);
        const auto lo = hex_digit_value(text[i + 2]);
        if (!hi || !lo || (*hi == 0 && *lo == 0)) {
            return std::nullopt;  // a bad escape, or a NUL no name may hold
        }
        out += static_cast<char>(*hi * 16 + *lo);
        i += 2;
    }
    return out;
}

std::variant<Route, RouteError> route(std::string_view method, std::string_view target) {
    if (target.empty() || target.front() != '/') {
        return RouteError{400, "the request target must be a path (origin-form)"};
    }
    const std::size_t q = target.find('?');
    const std::string_view path = target.substr(0, q);
    const std::string_view query = q == std::string_view::npos ? "" : target.substr(q + 1);
    const bool get = method == "GET";
    const bool post = method == "POST";
    const auto get_only = [&](Route r) -> std::variant<Route, RouteError> {
        if (!get) {
            return wrong_method(method, path, "GET");
        }
        if (!query.empty() && r.shape != Shape::events && r.shape != Shape::sessions) {
            return RouteError{400, std::string{path} + " takes no query"};
        }
        return r;
    };
    if (path == "/" || path == "/index.html") {
        return get_only({Shape::dashboard, std::nullopt, "", std::nullopt, false, 200, {}});
    }
    if (path == "/healthz") {
        return get_only({Shape::healthz, std::nullopt, "", std::nullopt, false, 200, {}});
    }
    if (path == "/metrics") {
        return get_only({Shape::metrics, Scope::view, "", std::nullopt, false, 200, {}});
    }
    constexpr std::string_view kApi = "/api/v1/";
    if (path.substr(0, kApi.size()) != kApi) {
        return not_found(path);
    }
    const auto parts = split_path(path.substr(kApi.size() - 1));
    if (parts.size() == 1) {
        const std::string_view what = parts[0];
        if (what == "status") {
            return get_only({Shape::json, Scope::view, "status", std::nullopt, false, 200, {}});
        }
        if (what == "stations") {
            return get_only({Shape::stations, Scope::view, "list", std::nullopt, false, 200, {}});
        }
        if (what == "events") {
            Route r{Shape::events, Scope::view, "subscribe", std::nullopt, false, 200, {}};
            if (!query.empty()) {
                constexpr std::string_view kSession = "session=";
                if (query.substr(0, kSession.size()) != kSession ||
                    query.find('&') != std::string_view::npos) {
                    return RouteError{400, "events takes one query, session=ID"};
                }
                r.session = percent_decode(query.substr(kSession.size()));
                if (!r.session || r.session->empty()) {
                    return RouteError{400, "session=: a bad percent escape or an empty id"};
                }
            }
            return get_only(r);
        }
        if (what == "sessions") {
            if (post) {
                return Route{Shape::json, Scope::control, "start", std::nullopt, true, 201, {}};
            }
            Route r{Shape::sessions, Scope::view, "list", std::nullopt, false, 200, {}};
            auto params = list_params(query);
            if (auto* e = std::get_if<RouteError>(&params)) {
                return get ? *e : wrong_method(method, path, "GET");
            }
            r.params = std::get<0>(std::move(params));
            return get_only(std::move(r));
        }
        if (what == "whoami") {
            return get_only({Shape::whoami, Scope::view, "", std::nullopt, false, 200, {}});
        }
        return not_found(path);
    }
    if (parts[0] != "sessions" || parts.size() > 3 || parts[1].empty()) {
        return not_found(path);
    }
    auto session = percent_decode(parts[1]);
    if (!session) {
        return RouteError{400, "a bad percent escape in the session id"};
    }
    if (parts.size() == 2) {
        return get_only({Shape::json, Scope::view, "show", session, false, 200, {}});
    }
    const std::string_view what = parts[2];
    struct Get {
        std::string_view name;
        Shape shape;
        std::string_view verb;
    };
    static constexpr std::array<Get, 5> kGets{{{"status", Shape::json, "status"},
                                               {"results", Shape::json, "results"},
                                               {"raw.csv", Shape::raw_csv, "results"},
                                               {"certificate.pdf", Shape::pdf, "certificate"},
                                               {"certificate.xml", Shape::xml, "certificate"}}};
    for (const auto& g : kGets) {
        if (what == g.name) {
            return get_only({g.shape, Scope::view, std::string{g.verb}, session, false, 200, {}});
        }
    }
    // reanalyse (issue 30 item 4): recomputes from the journal, a control-scope action.
    static constexpr std::array<std::string_view, 5> kControls{"pause", "resume", "abort",
                                                               "confirm", "reanalyse"};
    for (const auto v : kControls) {
        if (what == v) {
            if (!post) {
                return wrong_method(method, path, "POST");
            }
            return Route{Shape::json, Scope::control, std::string{v}, session, true, 200, {}};
        }
    }
    if (what == "issue") {
        if (!post) {
            return wrong_method(method, path, "POST");
        }
        // Issue 25: a signatory's token alone (docs/console.md "Tokens").
        return Route{Shape::json, Scope::issue, "issue", session, true, 200, {}};
    }
    return not_found(path);
}

std::optional<std::string> request_line(const Route& route, std::string_view body,
                                        const Principal& who, std::string& why) {
    Json request = Json::object();
    if (route.post && !body.empty()) {
        // Parsed with a depth limit (the callback sees every level before it is built), so
        // a hostile body cannot recurse past the control API's own limit.
        bool too_deep = false;
        // `d` counts from 0 at the body's own object, so d = 64 is the 65th level.
        const Json::parser_callback_t depth = [&](int d, Json::parse_event_t, Json&) {
            if (d >= kMaxDepth) {
                too_deep = true;
                return false;
            }
            return true;
        };
        request = Json::parse(body, depth, /*allow_exceptions=*/false);
        if (too_deep) {
            why = "the body nests deeper than " + std::to_string(kMaxDepth) + " levels";
            return std::nullopt;
        }
        if (request.is_discarded()) {
            why = "the body is not JSON";
            return std::nullopt;
        }
        if (!request.is_object()) {
            why = "the body must be a JSON object of the verb's fields";
            return std::nullopt;
        }
        for (const char* own : {"id", "verb", "session", "operator"}) {
            if (request.contains(own)) {
                why = std::string{"the body cannot give '"} + own + "': " +
                      (std::string_view{own} == "operator"  ? "it is the token's"
                       : std::string_view{own} == "session" ? "it is the path's"
                                                            : "the route gives it");
                return std::nullopt;
            }
        }
        if (route.verb == "issue" && request.contains("signatory")) {
            why =
                "the body cannot give 'signatory': it is the token's (an issue token is held "
                "by the signatory it names)";
            return std::nullopt;
        }
    } else if (!body.empty()) {
        why = "a GET takes no body";
        return std::nullopt;
    }
    request["id"] = 1;
    request["verb"] = route.verb;
    if (route.session && route.verb != "subscribe") {
        request["session"] = *route.session;
    }
    for (const auto& [field, value] : route.params) {
        if (field == "offset" || field == "limit") {
            // A number on the wire; the verb checks its range.
            const bool digits = !value.empty() && value.size() <= 15 &&
                                std::all_of(value.begin(), value.end(),
                                            [](char c) { return c >= '0' && c <= '9'; });
            if (!digits) {
                why = field + " must be a whole number";
                return std::nullopt;
            }
            request[field] = std::stoull(value);
        } else {
            request[field] = value;
        }
    }
    if (route.shape == Shape::xml) {
        request["format"] = "xml";
    }
    if (route.post) {
        request["operator"] = who.operator_name;
    }
    if (route.verb == "issue") {
        request["signatory"] = who.operator_name;  // checked a signatory when the token was made
    }
    try {
        return request.dump() + "\n";
    } catch (const Json::type_error&) {
        why = "the session id is not UTF-8";  // a percent-escaped byte that no text has
        return std::nullopt;
    }
}

unsigned status_for(std::string_view code) {
    if (code == "bad_request" || code == "unknown_verb") {
        return 400;
    }
    if (code == "not_found") {
        return 404;
    }
    if (code == "busy" || code == "invalid_state") {
        return 409;
    }
    if (code == "forbidden") {
        return 403;
    }
    if (code == "oversized") {
        return 413;
    }
    return 500;
}

}  // namespace gyrocal::http
