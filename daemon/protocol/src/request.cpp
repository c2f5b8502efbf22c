#include "gyrocal/control/request.hpp"

#include <set>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "gyrocal/control/text.hpp"

namespace gyrocal::control {

namespace {

constexpr std::array<std::string_view, kVerbs.size()> kVerbNames{
    "start", "status",       "pause",      "resume",       "abort",     "confirm",
    "list",  "show",         "results",    "certificate",  "subscribe", "verify",
    "issue", "token_create", "token_list", "token_revoke", "reanalyse", "preflight",
};

std::string known_verbs() {
    std::string text;
    for (const auto name : kVerbNames) {
        if (!text.empty()) {
            text += ", ";
        }
        text += name;
    }
    return text;
}

std::string in_quotes(std::string_view name) {
    std::string text{"'"};
    text += name;
    text += '\'';
    return text;
}

// nlohmann's what() starts with "[json.exception.parse_error.101] "; the reader wants the rest.
std::string strip_exception_tag(std::string_view what) {
    if (!what.empty() && what.front() == '[') {
        const auto end = what.find("] ");
        if (end != std::string_view::npos) {
            what.remove_prefix(end + 2);
        }
    }
    return std::string{what};
}

// Parses one request line into `out` through nlohmann's SAX interface, so that the limits hold
// while parsing (not after a DOM of any depth exists) and an error can name the field it is in:
// nesting deeper than kMaxRequestDepth, a number beyond a double (`1e400`, nlohmann's
// out_of_range.406) and a duplicate key are refused. Returns why the line is not a request's
// JSON, or nothing.
class RequestSax {
  public:
    using Dom = nlohmann::detail::json_sax_dom_parser<Json>;

    explicit RequestSax(Json& out) : dom_(out, false) {}

    bool null() { return value() && dom_.null(); }
    bool boolean(bool v) { return value() && dom_.boolean(v); }
    bool number_integer(Json::number_integer_t v) { return value() && dom_.number_integer(v); }
    bool number_unsigned(Json::number_unsigned_t v) { return value() && dom_.number_unsigned(v); }
    bool number_float(Json::number_float_t v, const std::string& text) {
        return value() && dom_.number_float(v, text);
    }
    bool string(std::string& v) { return value() && dom_.string(v); }
    bool binary(Json::binary_t& v) { return value() && dom_.binary(v); }
    bool start_object(std::size_t n) { return open(true) && dom_.start_object(n); }
    bool end_object() {
        levels_.pop_back();
        return dom_.end_object();
    }
    bool start_array(std::size_t n) { return open(false) && dom_.start_array(n); }
    bool end_array() {
        levels_.pop_back();
        return dom_.end_array();
    }
    bool key(std::string& k) {
        Level& level = levels_.back();
        if (!level.keys.insert(k).second) {
            problem_ = "duplicate field " + in_quotes(where(k)) + " (each field once)";
            return false;
        }
        level.key = k;
        return dom_.key(k);
    }
    bool parse_error(std::size_t byte, const std::string& /*token*/,
                     const nlohmann::detail::exception& error) {
        std::string message = strip_exception_tag(error.what());
        if (error.id == 406) {  // out_of_range: a number no double holds
            problem_ = "field " + in_quotes(current(true)) + ": " + message +
                       " (numbers must fit a double)";
        } else {
            problem_ = "malformed JSON at byte " + std::to_string(byte) + ": " + message;
        }
        return false;
    }

    const std::optional<std::string>& problem() const { return problem_; }

  private:
    struct Level {
        bool object = false;
        std::string key;             // the object's current key
        std::size_t index = 0;       // the array's next index
        std::set<std::string> keys;  // keys seen so far (objects)
    };

    // A value at the current position: count it when inside an array.
    bool value() {
        if (!levels_.empty() && !levels_.back().object) {
            ++levels_.back().index;
        }
        return true;
    }
    bool open(bool object) {
        value();
        if (levels_.size() >= kMaxRequestDepth) {
            problem_ = "field " + in_quotes(current()) + " nests deeper than the limit of " +
                       std::to_string(kMaxRequestDepth) + " levels";
            return false;
        }
        levels_.push_back(Level{object, {}, 0, {}});
        return true;
    }
    // The field being read, as "a.b[2]". A value being parsed when an error strikes is not
    // counted in its array yet (`pending`); a container being opened is.
    std::string path(std::size_t levels, bool pending) const {
        std::string text;
        for (std::size_t i = 0; i < levels; ++i) {
            const Level& level = levels_[i];
            if (level.object) {
                if (!level.key.empty()) {
                    text += (text.empty() ? "" : ".") + level.key;
                }
            } else {
                const bool last = i + 1 == levels_.size();
                const std::size_t index =
                    (last && pending) || level.index == 0 ? level.index : level.index - 1;
                text += "[" + std::to_string(index) + "]";
            }
        }
        return text;
    }
    std::string current(bool pending = false) const {
        const std::string text = path(levels_.size(), pending);
        return text.empty() ? std::string{"(the request)"} : text;
    }
    // A key of the innermost object: the path to that object, then the key.
    std::string where(const std::string& key) const {
        const std::string text = path(levels_.empty() ? 0 : levels_.size() - 1, false);
        return text.empty() ? key : text + "." + key;
    }

    Dom dom_;
    std::vector<Level> levels_;
    std::optional<std::string> problem_;
};

std::optional<std::string> parse_request_json(std::string_view line, Json& out) {
    RequestSax sax{out};
    try {
        const bool ok = Json::sax_parse(line, &sax);
        if (sax.problem()) {
            return sax.problem();
        }
        if (!ok) {
            return std::string{"malformed JSON"};
        }
    } catch (const std::exception& error) {
        // The DOM parser's own checks (e.g. out_of_range.408) and allocation failures: still a
        // bad line, never an exception out of the decoder.
        return "malformed JSON: " + strip_exception_tag(error.what());
    }
    return std::nullopt;
}

// YYYY-MM-DD, digits where digits go (the calendar is the query's: no such day matches none).
bool is_iso_date(std::string_view t) {
    if (t.size() != 10 || t[4] != '-' || t[7] != '-') {
        return false;
    }
    for (std::size_t i : {0U, 1U, 2U, 3U, 5U, 6U, 8U, 9U}) {
        if (t[i] < '0' || t[i] > '9') {
            return false;
        }
    }
    return true;
}

RequestError bad_request(std::string message, const Json& id) {
    return RequestError{ErrorCode::bad_request, std::move(message), id};
}

// Reads a verb's fields out of the request object, recording the first thing wrong.
class FieldReader {
  public:
    FieldReader(const Json& object, const Json& id) : object_(object), id_(id) {}

    std::string required_string(const char* name) {
        const auto it = object_.find(name);
        if (it == object_.end()) {
            fail(quoted_field(name) + " is missing (expected a non-empty string)");
            return {};
        }
        return string_value(name, *it).value_or(std::string{});
    }

    std::optional<std::string> optional_string(const char* name) {
        const auto it = object_.find(name);
        if (it == object_.end()) {
            return std::nullopt;
        }
        return string_value(name, *it);
    }

    bool optional_bool(const char* name) {
        const auto it = object_.find(name);
        if (it == object_.end()) {
            return false;
        }
        if (!it->is_boolean()) {
            fail(quoted_field(name) + " must be a boolean, got " + std::string{describe_type(*it)});
            return false;
        }
        return it->get<bool>();
    }

    // A whole number in [lo, hi], or nothing when absent.
    std::optional<std::uint64_t> optional_count(const char* name, std::uint64_t lo,
                                                std::uint64_t hi) {
        const auto it = object_.find(name);
        if (it == object_.end()) {
            return std::nullopt;
        }
        if (!it->is_number_unsigned() || it->get<std::uint64_t>() < lo ||
            it->get<std::uint64_t>() > hi) {
            fail(quoted_field(name) + " must be a whole number from " + std::to_string(lo) +
                 " to " + std::to_string(hi));
            return std::nullopt;
        }
        return it->get<std::uint64_t>();
    }

    const std::optional<RequestError>& error() const { return error_; }

    // A field's value the verb refuses (the first problem is the one reported).
    void reject(std::string message) { fail(std::move(message)); }

  private:
    static std::string quoted_field(const char* name) { return "field " + in_quotes(name); }

    std::optional<std::string> string_value(const char* name, const Json& value) {
        if (!value.is_string()) {
            fail(quoted_field(name) + " must be a non-empty string, got " +
                 std::string{describe_type(value)});
            return std::nullopt;
        }
        auto text = value.get<std::string>();
        if (text.empty()) {
            fail(quoted_field(name) + " must be a non-empty string, got an empty string");
            return std::nullopt;
        }
        const std::size_t limit =
            std::string_view{name} == "procedure" ? kMaxPathBytes : kMaxNameBytes;
        if (const auto problem = text_problem(text, limit)) {
            fail(quoted_field(name) + " " + *problem);
            return std::nullopt;
        }
        return text;
    }

    void fail(std::string message) {
        if (!error_) {
            error_ = bad_request(std::move(message), id_);
        }
    }

    const Json& object_;
    const Json& id_;
    std::optional<RequestError> error_;
};

// The fields a verb accepts besides "id" and "verb".
constexpr std::array<const char*, 11> kStartFields{
    "station",      "procedure", "instrument_model", "instrument_serial", "operator", "unattended",
    "manufacturer", "customer",  "customer_address", "language",          "override"};
constexpr std::array<const char*, 2> kCertificateFields{"session", "format"};
constexpr std::array<const char*, 7> kIssueFields{"session",    "signatory", "operator", "replaces",
                                                  "correction", "reason",    "dry_run"};
constexpr std::array<const char*, 1> kSessionFields{"session"};
constexpr std::array<const char*, 2> kResultsFields{"session", "static_from"};
constexpr std::array<const char*, 2> kControlFields{"session", "operator"};
constexpr std::array<const char*, 3> kPauseFields{"session", "immediate", "operator"};
constexpr std::array<const char*, 3> kConfirmFields{"session", "prompt_id", "operator"};
constexpr std::array<const char*, 3> kTokenCreateFields{"name", "scope", "operator"};
constexpr std::array<const char*, 1> kTokenRevokeFields{"name"};
constexpr std::array<const char*, 2> kPreflightFields{"station", "procedure"};
constexpr std::array<const char*, 7> kListFields{
    "state", "station", "instrument_serial", "customer", "date", "offset", "limit"};

std::span<const char* const> fields_of(Verb verb) {
    switch (verb) {
        case Verb::start:
            return kStartFields;
        case Verb::resume:
        case Verb::abort:
        case Verb::reanalyse:
            return kControlFields;
        case Verb::status:
        case Verb::results:
            return kResultsFields;
        case Verb::show:
        case Verb::subscribe:
        case Verb::verify:
            return kSessionFields;
        case Verb::certificate:
            return kCertificateFields;
        case Verb::issue:
            return kIssueFields;
        case Verb::pause:
            return kPauseFields;
        case Verb::confirm:
            return kConfirmFields;
        case Verb::token_create:
            return kTokenCreateFields;
        case Verb::token_revoke:
            return kTokenRevokeFields;
        case Verb::preflight:
            return kPreflightFields;
        case Verb::list:
            return kListFields;
        case Verb::token_list:
            return {};
    }
    return {};
}

std::optional<RequestError> check_unknown_fields(const Json& object, Verb verb, const Json& id) {
    const auto accepted = fields_of(verb);
    for (const auto& [key, value] : object.items()) {
        if (key == "id" || key == "verb") {
            continue;
        }
        bool known = false;
        for (const char* field : accepted) {
            known = known || key == field;
        }
        if (!known) {
            std::string message = "unknown field " + in_quotes(key) + " for verb " +
                                  in_quotes(to_string(verb)) + " (accepted: ";
            std::string list;
            for (const char* field : accepted) {
                list += list.empty() ? "" : ", ";
                list += field;
            }
            message += list.empty() ? std::string{"none"} : list;
            message += ')';
            return bad_request(std::move(message), id);
        }
    }
    return std::nullopt;
}

Command read_command(Verb verb, FieldReader& in) {
    switch (verb) {
        case Verb::start: {
            StartRequest start;
            start.station = in.required_string("station");
            start.procedure = in.required_string("procedure");
            start.instrument_model = in.required_string("instrument_model");
            start.instrument_serial = in.required_string("instrument_serial");
            start.operator_name = in.required_string("operator");
            start.unattended = in.optional_bool("unattended");
            start.manufacturer = in.optional_string("manufacturer").value_or("");
            start.customer = in.optional_string("customer").value_or("");
            start.customer_address = in.optional_string("customer_address").value_or("");
            start.language = in.optional_string("language").value_or("zh-en");
            if (start.language != "zh-en" && start.language != "zh" && start.language != "en") {
                in.reject("field \"language\" must be \"zh-en\", \"zh\" or \"en\"");
            }
            start.override_reason = in.optional_string("override");
            return start;
        }
        case Verb::status:
            return StatusRequest{in.optional_string("session")};
        case Verb::pause: {
            PauseRequest pause;
            pause.session = in.required_string("session");
            pause.immediate = in.optional_bool("immediate");
            pause.operator_name = in.required_string("operator");
            return pause;
        }
        case Verb::resume: {
            ResumeRequest resume;
            resume.session = in.required_string("session");
            resume.operator_name = in.required_string("operator");
            return resume;
        }
        case Verb::abort: {
            AbortRequest abort;
            abort.session = in.required_string("session");
            abort.operator_name = in.required_string("operator");
            return abort;
        }
        case Verb::confirm: {
            ConfirmRequest confirm;
            confirm.session = in.required_string("session");
            confirm.prompt_id = in.optional_string("prompt_id");
            confirm.operator_name = in.required_string("operator");
            return confirm;
        }
        case Verb::list: {
            ListRequest list;
            list.state = in.optional_string("state");
            list.station = in.optional_string("station");
            list.instrument_serial = in.optional_string("instrument_serial");
            list.customer = in.optional_string("customer");
            list.date = in.optional_string("date");
            if (list.date && !is_iso_date(*list.date)) {
                in.reject("field \"date\" must be a date, YYYY-MM-DD");
            }
            list.offset = in.optional_count("offset", 0, std::uint64_t{1} << 40U);
            list.limit = in.optional_count("limit", 1, kMaxListLimit);
            return list;
        }
        case Verb::show:
            return ShowRequest{in.required_string("session")};
        case Verb::results: {
            ResultsRequest r{in.required_string("session")};
            r.static_from = in.optional_count("static_from", 0, std::uint64_t{1} << 40U);
            return r;
        }
        case Verb::certificate: {
            CertificateRequest c{in.required_string("session")};
            const auto format = in.optional_string("format").value_or("pdf");
            if (format != "pdf" && format != "xml") {
                in.reject("field \"format\" must be \"pdf\" or \"xml\"");
            }
            c.xml = format == "xml";
            return c;
        }
        case Verb::subscribe:
            return SubscribeRequest{in.optional_string("session")};
        case Verb::verify:
            return VerifyRequest{in.required_string("session")};
        case Verb::issue: {
            IssueRequest issue;
            issue.session = in.required_string("session");
            issue.signatory = in.required_string("signatory");
            issue.operator_name = in.required_string("operator");
            issue.replaces = in.optional_string("replaces");
            issue.correction = in.optional_string("correction");
            issue.reason = in.optional_string("reason");
            issue.dry_run = in.optional_bool("dry_run");
            if (issue.correction && *issue.correction != "amendment" &&
                *issue.correction != "substitution") {
                in.reject("field \"correction\" must be \"amendment\" or \"substitution\"");
            }
            if ((issue.replaces || issue.correction || issue.reason) &&
                !(issue.replaces && issue.correction && issue.reason)) {
                in.reject(
                    "a correction names \"replaces\", \"correction\" and \"reason\" together");
            }
            return issue;
        }
        case Verb::token_create: {
            TokenCreateRequest create;
            create.name = in.required_string("name");
            if (create.name.size() > kMaxTokenNameBytes) {
                in.reject("field \"name\" is " + std::to_string(create.name.size()) +
                          " bytes, more than the limit of " + std::to_string(kMaxTokenNameBytes));
            }
            create.scope = in.required_string("scope");
            if (!create.scope.empty() && create.scope != "view" && create.scope != "control" &&
                create.scope != "admin" && create.scope != "issue") {
                in.reject("field \"scope\" must be \"view\", \"control\", \"admin\" or \"issue\"");
            }
            create.operator_name = in.optional_string("operator");
            return create;
        }
        case Verb::token_list:
            return TokenListRequest{};
        case Verb::token_revoke:
            return TokenRevokeRequest{in.required_string("name")};
        case Verb::reanalyse: {
            ReanalyseRequest reanalyse;
            reanalyse.session = in.required_string("session");
            reanalyse.operator_name = in.required_string("operator");
            return reanalyse;
        }
        case Verb::preflight: {
            PreflightRequest preflight;
            preflight.station = in.required_string("station");
            preflight.procedure = in.required_string("procedure");
            return preflight;
        }
    }
    return ListRequest{};
}

void put_optional(Json& out, const char* name, const std::optional<std::string>& value) {
    if (value) {
        out[name] = *value;
    }
}

}  // namespace

std::string_view to_string(Verb verb) {
    const auto index = static_cast<std::size_t>(verb);
    return index < kVerbNames.size() ? kVerbNames[index] : std::string_view{"unknown"};
}

std::optional<Verb> parse_verb(std::string_view name) {
    for (std::size_t i = 0; i < kVerbNames.size(); ++i) {
        if (kVerbNames[i] == name) {
            return kVerbs[i];
        }
    }
    return std::nullopt;
}

Verb verb_of(const Command& command) {
    return kVerbs[command.index()];
}

DecodedRequest decode_request(std::string_view line) {
    Json object;
    if (auto problem = parse_request_json(line, object)) {
        return bad_request(std::move(*problem), Json{});
    }
    if (!object.is_object()) {
        return bad_request(
            "a request must be a JSON object, got " + std::string{describe_type(object)}, Json{});
    }

    Json id;  // null unless the request carries a scalar one
    if (const auto it = object.find("id"); it != object.end()) {
        if (it->is_structured() || it->is_binary()) {
            return bad_request(
                "field 'id' must be a JSON scalar (string, number, boolean or null), got " +
                    std::string{describe_type(*it)},
                Json{});
        }
        id = *it;
    }

    const auto verb_field = object.find("verb");
    if (verb_field == object.end()) {
        return bad_request(
            "field 'verb' is missing (expected a string, one of: " + known_verbs() + ")", id);
    }
    if (!verb_field->is_string()) {
        return bad_request(
            "field 'verb' must be a string, got " + std::string{describe_type(*verb_field)}, id);
    }
    const auto& verb_name = verb_field->get_ref<const std::string&>();
    const auto verb = parse_verb(verb_name);
    if (!verb) {
        return RequestError{
            ErrorCode::unknown_verb,
            "unknown verb " + in_quotes(verb_name) + " (known: " + known_verbs() + ")", id};
    }

    if (auto unknown = check_unknown_fields(object, *verb, id)) {
        return std::move(*unknown);
    }
    FieldReader reader{object, id};
    Command command = read_command(*verb, reader);
    if (reader.error()) {
        return *reader.error();
    }
    return Request{std::move(id), std::move(command)};
}

std::string encode_request(const Request& request) {
    Json out = Json::object();
    out["id"] = request.id;
    out["verb"] = to_string(verb_of(request.command));
    std::visit(
        [&out](const auto& command) {
            using T = std::decay_t<decltype(command)>;
            if constexpr (std::is_same_v<T, StartRequest>) {
                out["station"] = command.station;
                out["procedure"] = command.procedure;
                out["instrument_model"] = command.instrument_model;
                out["instrument_serial"] = command.instrument_serial;
                out["operator"] = command.operator_name;
                out["unattended"] = command.unattended;
                for (const auto& [name, value] :
                     {std::pair{"manufacturer", &command.manufacturer},
                      std::pair{"customer", &command.customer},
                      std::pair{"customer_address", &command.customer_address}}) {
                    if (!value->empty()) {
                        out[name] = *value;
                    }
                }
                if (command.language != "zh-en") {
                    out["language"] = command.language;
                }
                put_optional(out, "override", command.override_reason);
            } else if constexpr (std::is_same_v<T, StatusRequest> ||
                                 std::is_same_v<T, SubscribeRequest>) {
                put_optional(out, "session", command.session);
            } else if constexpr (std::is_same_v<T, PauseRequest>) {
                out["session"] = command.session;
                out["immediate"] = command.immediate;
                out["operator"] = command.operator_name;
            } else if constexpr (std::is_same_v<T, ConfirmRequest>) {
                out["session"] = command.session;
                put_optional(out, "prompt_id", command.prompt_id);
                out["operator"] = command.operator_name;
            } else if constexpr (std::is_same_v<T, ResumeRequest> ||
                                 std::is_same_v<T, AbortRequest> ||
                                 std::is_same_v<T, ReanalyseRequest>) {
                out["session"] = command.session;
                out["operator"] = command.operator_name;
            } else if constexpr (std::is_same_v<T, ListRequest>) {
                put_optional(out, "state", command.state);
                put_optional(out, "station", command.station);
                put_optional(out, "instrument_serial", command.instrument_serial);
                put_optional(out, "customer", command.customer);
                put_optional(out, "date", command.date);
                if (command.offset) {
                    out["offset"] = *command.offset;
                }
                if (command.limit) {
                    out["limit"] = *command.limit;
                }
            } else if constexpr (std::is_same_v<T, TokenListRequest>) {
                // no fields
            } else if constexpr (std::is_same_v<T, TokenCreateRequest>) {
                out["name"] = command.name;
                out["scope"] = command.scope;
                put_optional(out, "operator", command.operator_name);
            } else if constexpr (std::is_same_v<T, TokenRevokeRequest>) {
                out["name"] = command.name;
            } else if constexpr (std::is_same_v<T, PreflightRequest>) {
                out["station"] = command.station;
                out["procedure"] = command.procedure;
            } else if constexpr (std::is_same_v<T, ResultsRequest>) {
                out["session"] = command.session;
                if (command.static_from) {
                    out["static_from"] = *command.static_from;
                }
            } else if constexpr (std::is_same_v<T, CertificateRequest>) {
                out["session"] = command.session;
                if (command.xml) {
                    out["format"] = "xml";
                }
            } else if constexpr (std::is_same_v<T, IssueRequest>) {
                out["session"] = command.session;
                out["signatory"] = command.signatory;
                out["operator"] = command.operator_name;
                put_optional(out, "replaces", command.replaces);
                put_optional(out, "correction", command.correction);
                put_optional(out, "reason", command.reason);
                if (command.dry_run) {
                    out["dry_run"] = true;
                }
            } else {
                out["session"] = command.session;
            }
        },
        request.command);
    return to_line(out);
}

}  // namespace gyrocal::control
