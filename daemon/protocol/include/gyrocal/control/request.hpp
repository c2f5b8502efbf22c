#pragma once
// Requests of the control API, one JSON object per line:
//   {"id": <any JSON scalar, echoed in the reply>, "verb": "<verb>", <the verb's fields>}
// "id" may be left out (the reply then carries "id":null). Every field a verb does not name is
// refused, so a misspelt field is an error and not silently ignored.
//
//   start        station, procedure, instrument_model, instrument_serial, operator: string;
//                unattended: boolean (optional, false); manufacturer, customer,
//                customer_address: string (optional, for the certificate); language: "zh-en"
//                (the default), "zh" or "en"; override: string (optional: the reason to run
//                with a standard past its due date, journalled and printed)
//   status       session: string (optional: every station's current session)
//   pause        session: string; immediate: boolean (optional, false: at the next run boundary);
//                operator: string
//   resume       session: string; operator: string
//   abort        session: string; operator: string
//   confirm      session: string; prompt_id: string (optional: the pending prompt);
//                operator: string
//   list         state, station, instrument_serial, customer, date (YYYY-MM-DD): string;
//                offset, limit: number (all optional; any of them: one page, issue 25)
//   show         session: string
//   results      session: string
//   certificate  session: string; format: "pdf" (the default) or "xml" (the DCC)
//   subscribe    session: string (optional: every session's events)
//   verify       session: string
//   issue        session, signatory, operator: string; replaces, correction ("amendment" or
//                "substitution"), reason: string (a correction names all three); dry_run:
//                boolean (the number it would take, nothing issued)
//   token_create name: string (at most kMaxTokenNameBytes); scope: "view", "control" or
//                "admin"; operator: string (optional: the name) (docs/console.md "Tokens")
//   token_list   —
//   token_revoke name: string
//   reanalyse    session, operator: string (issue 30 item 4: the results and the draft
//                certificate made again from the journal's record)
//   preflight    station, procedure: string (issue 24 item 5: the checks before a night, with
//                the environment history the daemon keeps; docs/operating.md "Before a night")
//
// A control verb's "operator" names who asks, and is required; the daemon refuses the request
// (forbidden) when it is not the session's operator.
//
// Required strings, and optional ones when present, must be non-empty printable UTF-8 of at most
// kMaxNameBytes (the procedure: kMaxPathBytes; see text.hpp). A request nests at most
// kMaxRequestDepth levels, its numbers fit a double and its keys are unique. Decoding never
// throws: each way a line can be wrong is a RequestError naming the field, which encode_error()
// turns into the reply.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "gyrocal/control/wire.hpp"

namespace gyrocal::control {

// Objects and arrays a request may nest: a request is one flat object, so this is only a bound
// on what a hostile line can make the parser and the DOM hold.
inline constexpr std::size_t kMaxRequestDepth = 64;
// A web console token's name (docs/console.md "Tokens"): tokens::kMaxNameBytes, which the daemon
// checks again.
inline constexpr std::size_t kMaxTokenNameBytes = 64;

enum class Verb {
    start,
    status,
    pause,
    resume,
    abort,
    confirm,
    list,
    show,
    results,
    certificate,
    subscribe,
    verify,
    issue,
    token_create,
    token_list,
    token_revoke,
    reanalyse,
    preflight,
};

inline constexpr std::array<Verb, 18> kVerbs{
    Verb::start,        Verb::status,    Verb::pause,     Verb::resume,       Verb::abort,
    Verb::confirm,      Verb::list,      Verb::show,      Verb::results,      Verb::certificate,
    Verb::subscribe,    Verb::verify,    Verb::issue,     Verb::token_create, Verb::token_list,
    Verb::token_revoke, Verb::reanalyse, Verb::preflight,
};

std::string_view to_string(Verb verb);
std::optional<Verb> parse_verb(std::string_view name);

struct StartRequest {
    std::string station;
    std::string procedure;
    std::string instrument_model;
    std::string instrument_serial;
    std::string operator_name;  // "operator" on the wire
    bool unattended = false;
    std::string manufacturer;  // optional fields: "" when absent
    std::string customer;
    std::string customer_address;
    std::string language = "zh-en";
    std::optional<std::string> override_reason;  // "override" on the wire

    bool operator==(const StartRequest&) const = default;
};
struct StatusRequest {
    std::optional<std::string> session;
    bool operator==(const StatusRequest&) const = default;
};
struct PauseRequest {
    std::string session;
    bool immediate = false;
    std::string operator_name;  // "operator" on the wire
    bool operator==(const PauseRequest&) const = default;
};
struct ResumeRequest {
    std::string session;
    std::string operator_name;  // "operator" on the wire
    bool operator==(const ResumeRequest&) const = default;
};
struct AbortRequest {
    std::string session;
    std::string operator_name;  // "operator" on the wire
    bool operator==(const AbortRequest&) const = default;
};
struct ConfirmRequest {
    std::string session;
    std::optional<std::string> prompt_id;
    std::string operator_name;  // "operator" on the wire
    bool operator==(const ConfirmRequest&) const = default;
};
// `list` with any of these is the past sessions' query (issue 25 item 4): its `sessions` are
// one page, newest first, with `total`, `offset` and `limit`; without, every session.
struct ListRequest {
    std::optional<std::string> state;
    std::optional<std::string> station;
    std::optional<std::string> instrument_serial;
    std::optional<std::string> customer;
    std::optional<std::string> date;  // YYYY-MM-DD, UTC
    std::optional<std::uint64_t> offset;
    std::optional<std::uint64_t> limit;  // 1 to kMaxListLimit
    bool query() const {
        return state || station || instrument_serial || customer || date || offset || limit;
    }
    bool operator==(const ListRequest&) const = default;
};
inline constexpr std::uint64_t kMaxListLimit = 500;
struct ShowRequest {
    std::string session;
    bool operator==(const ShowRequest&) const = default;
};
struct ResultsRequest {
    std::string session;
    // A static record's rows from this one (issue 27 item 1): the reply carries at most
    // kStaticRowsPerReply of them as "static_csv" and "static_next" for the next page. Absent,
    // the reply says only how many rows there are ("static_rows"), so results stay small.
    std::optional<std::uint64_t> static_from = std::nullopt;
    bool operator==(const ResultsRequest&) const = default;
};
// About 2 MB of static.csv a reply at ~20 bytes a row (at most ~40: 4 MB), well inside a
// client's default reply queue (clients.reply_queue_kib, 8 MiB).
inline constexpr std::uint64_t kStaticRowsPerReply = 100'000;
struct CertificateRequest {
    std::string session;
    bool xml = false;  // "format": "xml": the DCC instead of the PDF
    bool operator==(const CertificateRequest&) const = default;
};
struct SubscribeRequest {
    std::optional<std::string> session;
    bool operator==(const SubscribeRequest&) const = default;
};
// The session's hash chain in the journal, recomputed (Journal::verify).
struct VerifyRequest {
    std::string session;
    bool operator==(const VerifyRequest&) const = default;
};

// A finished session's certificate issued by a signatory of the laboratory (17025 7.8.8): the
// next number, frozen. A correction names the number it replaces, how and why.
struct IssueRequest {
    std::string session;
    std::string signatory;
    std::string operator_name;  // who asks; "operator" on the wire
    std::optional<std::string> replaces;
    std::optional<std::string> correction;
    std::optional<std::string> reason;
    // Checks everything and answers the number it would take, issuing nothing (issue 25: the
    // console shows the number before the signatory confirms).
    bool dry_run = false;
    bool operator==(const IssueRequest&) const = default;
};

// A bearer token for the web console (docs/console.md "Tokens"), shown once in the reply. The scope
// is checked here to be one of the three; the name's rules are the token store's.
struct TokenCreateRequest {
    std::string name;
    std::string scope;                         // "view", "control", "admin" or "issue"
    std::optional<std::string> operator_name;  // "operator" on the wire; the name when absent
    bool operator==(const TokenCreateRequest&) const = default;
};
struct TokenListRequest {
    bool operator==(const TokenListRequest&) const = default;
};
struct TokenRevokeRequest {
    std::string name;
    bool operator==(const TokenRevokeRequest&) const = default;
};

// A session's results and draft certificate recomputed from its journal record alone (issue 30
// item 4): one broken while its results were stored is finished by it. `operator` names who
// asks, for the journal's reanalyse event.
struct ReanalyseRequest {
    std::string session;
    std::string operator_name;  // "operator" on the wire
    bool operator==(const ReanalyseRequest&) const = default;
};

// The checks `start` makes, asked ahead (issue 24 item 5): the station's name and the
// procedure as `start` takes them.
struct PreflightRequest {
    std::string station;
    std::string procedure;
    bool operator==(const PreflightRequest&) const = default;
};

// Alternatives in the order of Verb.
using Command =
    std::variant<StartRequest, StatusRequest, PauseRequest, ResumeRequest, AbortRequest,
                 ConfirmRequest, ListRequest, ShowRequest, ResultsRequest, CertificateRequest,
                 SubscribeRequest, VerifyRequest, IssueRequest, TokenCreateRequest,
                 TokenListRequest, TokenRevokeRequest, ReanalyseRequest, PreflightRequest>;

Verb verb_of(const Command& command);

struct Request {
    Json id;  // a scalar: string, number, boolean or null
    Command command;
};

// Why a line is not a request. `id` is the request's own when it could be read (so the error
// reply still matches it up), else null.
struct RequestError {
    ErrorCode code = ErrorCode::bad_request;
    std::string message;
    Json id;
};

class [[nodiscard]] DecodedRequest {
  public:
    DecodedRequest(Request request) : state_(std::move(request)) {}   // NOLINT
    DecodedRequest(RequestError error) : state_(std::move(error)) {}  // NOLINT

    bool ok() const { return std::holds_alternative<Request>(state_); }
    explicit operator bool() const { return ok(); }
    const Request& request() const { return std::get<Request>(state_); }
    const RequestError& error() const { return std::get<RequestError>(state_); }

  private:
    std::variant<Request, RequestError> state_;
};

// One line, without its '\n' (what LineAssembler yields).
DecodedRequest decode_request(std::string_view line);

// The line a client sends for `request`, '\n'-terminated; decode_request() reads it back.
std::string encode_request(const Request& request);

}  // namespace gyrocal::control
