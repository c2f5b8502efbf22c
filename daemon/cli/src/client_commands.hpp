#pragma once
// The client verbs of the command line (notes/api.md "CLI"): each sends requests to gyrocald
// over a ClientConnection and renders the replies. Private to the cli library; cli.cpp
// dispatches to them.

#include <chrono>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "gyrocal/cli/client_connection.hpp"
#include "gyrocal/control/request.hpp"
#include "gyrocal/control/wire.hpp"

namespace gyrocal::cli {

// What the global options say, and what the terminal is.
struct ClientOptions {
    std::string socket_path;
    std::chrono::milliseconds timeout{10000};  // connect and reply timeout (--timeout)
    bool err_is_tty = false;                   // standard error is a terminal: redraw with \r
};

// The connection, or nullptr after printing why there is none to `err`.
std::unique_ptr<ClientConnection> connect(const ClientOptions& options, std::ostream& err);

// One request on a connection. On an ok reply `body` is the reply without "id" and "ok" and
// the result is kExitOk; otherwise the error is printed and the result is the exit code:
// 1 for a daemon refusal (busy, not_found, invalid_state, forbidden, internal) or a failed
// exchange (timeout, connection lost), 2 for bad_request, unknown_verb and oversized.
int exchange(ClientConnection& connection, const control::Command& command, control::Json& body,
             std::ostream& err, std::vector<control::Json>* events = nullptr);
// connect() and exchange() for a verb that sends one request (3 when unreachable).
int call(const ClientOptions& options, const control::Command& command, control::Json& body,
         std::ostream& err);

// The exit code for an error reply's code.
int exit_code_for(const std::string& error_code);

// "1:02:03" (h:mm:ss) for a duration in seconds; "-" for null or a non-number.
std::string format_hms(const control::Json& seconds);
std::string format_hms(double seconds);
// A JSON scalar as a person reads it: strings bare, null as "-", numbers as they are.
std::string text_of(const control::Json& value);
// 1-based run number from the wire's 0-based index (null before the first run).
std::string run_of(const control::Json& index, const control::Json& count);

// The states after which a session never changes again.
bool is_final_state(const std::string& state);

// The verbs' parsed arguments (app.cpp declares their options).
struct StartArgs {
    control::StartRequest request;
    bool json = false;
};
struct StatusArgs {
    std::optional<std::string> session;  // every live session when absent
    bool json = false;
};
struct IssueArgs {
    std::string session;
    std::string signatory;
    std::optional<std::string> operator_name;  // the signatory when absent
    std::optional<std::string> replaces;
    std::optional<std::string> correction;  // amendment | substitution
    std::optional<std::string> reason;
    bool json = false;
};
// pause, resume, abort, confirm, reanalyse
struct ControlArgs {
    std::string session;
    std::string operator_name;          // the session's operator: the daemon acts for no one else
    bool immediate = false;             // pause only
    std::optional<std::string> prompt;  // confirm only
    bool json = false;
};
// show, results, list (no session)
struct SessionArgs {
    std::string session;
    bool json = false;
};
// certificate, export
struct ExportArgs {
    std::string session;
    std::string out;   // the file (certificate) or directory (export)
    bool xml = false;  // certificate only: the DCC instead of the PDF
};
struct VerifyArgs {
    std::string session;
    std::optional<std::string> journal;  // read the SQLite file itself, no daemon
    // The station's public key given out of band (issue 30 item 2): every signed head must be
    // its; needs --journal.
    std::optional<std::string> public_key;
    // --dcc FILE [--cert PEM] (issue 30 item 3): a DCC's XML signature, here; no session.
    std::optional<std::string> dcc;
    std::optional<std::string> cert;
    bool json = false;
};
// gyrocal verify --dcc: the DCC's enveloped signature verified through libxmlsec1.
int verify_dcc_command(const VerifyArgs& a, std::ostream& out, std::ostream& err);

// key create, key show (issue 30 item 2)
struct KeyArgs {
    std::string file;  // the private key; empty: the default for its kind
    bool dcc = false;  // the laboratory's DCC key (RSA, with a self-signed X.509 certificate)
    std::string name = "gyrocal laboratory DCC signing key";  // --dcc: the certificate's CN
};
inline constexpr const char* kDefaultStationKey = "/var/lib/gyrocald/station-key.pem";
inline constexpr const char* kDefaultDccKey = "/var/lib/gyrocald/dcc-key.pem";
int key_create_command(const KeyArgs& a, std::ostream& out, std::ostream& err);
int key_show_command(const KeyArgs& a, std::ostream& out, std::ostream& err);

// token create
struct TokenArgs {
    std::string name;
    std::string scope;                         // view | control | admin | issue
    std::optional<std::string> operator_name;  // the name when absent (the daemon's default)
};

// The verbs.
int start_command(const StartArgs& a, const ClientOptions& options, std::ostream& out,
                  std::ostream& err);
int status_command(const StatusArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err);
int issue_command(const IssueArgs& a, const ClientOptions& options, std::ostream& out,
                  std::ostream& err);
// pause, resume, abort, confirm, reanalyse
int control_command(const std::string& verb, const ControlArgs& a, const ClientOptions& options,
                    std::ostream& out, std::ostream& err);
int list_command(bool json, const ClientOptions& options, std::ostream& out, std::ostream& err);
int show_command(const SessionArgs& a, const ClientOptions& options, std::ostream& out,
                 std::ostream& err);
int results_command(const SessionArgs& a, const ClientOptions& options, std::ostream& out,
                    std::ostream& err);
int certificate_command(const ExportArgs& a, const ClientOptions& options, std::ostream& out,
                        std::ostream& err);
int export_command(const ExportArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err);
int watch_command(const std::string& session, const ClientOptions& options, std::ostream& out,
                  std::ostream& err);
int subscribe_command(const std::optional<std::string>& session, const ClientOptions& options,
                      std::ostream& out, std::ostream& err);
// The session's journal chain, by the daemon or (--journal PATH) from the file itself.
int verify_command(const VerifyArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err);

// The web console's tokens (docs/console.md "Tokens"): create prints the token alone on stdout.
int token_create_command(const TokenArgs& a, const ClientOptions& options, std::ostream& out,
                         std::ostream& err);
int token_list_command(bool json, const ClientOptions& options, std::ostream& out,
                       std::ostream& err);
int token_revoke_command(const std::string& name, const ClientOptions& options, std::ostream& out,
                         std::ostream& err);

// The STATUS object (api.md) as the lines `gyrocal status` prints.
void print_status(std::ostream& out, const control::Json& status);

}  // namespace gyrocal::cli
