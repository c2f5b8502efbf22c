// `gyrocal verify SESSION`: the session's hash chain in the journal, recomputed (issue 12, ISO/IEC
// 17025 7.5), by the daemon or, with --journal PATH, here from the SQLite file opened for reading
// (an offline check, no daemon needed). Exit 0 when the chain is intact, 1 with the first bad
// row when it is not. Every signed head is checked (issue 30 item 2), with the key each head
// is recorded as signed by, or with --public-key FILE, the station key given out of band; the
// line says which key was trusted, and a chain without signatures is said to be unsigned.

#include <ostream>

#include "client_commands.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/control/text.hpp"
#include "gyrocal/journal/journal.hpp"

namespace gyrocal::cli {

using control::Json;

int verify_command(const VerifyArgs& a, const ClientOptions& options, std::ostream& out,
                   std::ostream& err) {
    if (a.dcc) {
        return verify_dcc_command(a, out, err);
    }
    const std::string& session = a.session;
    if (session.empty()) {
        err << "gyrocal verify: a SESSION is needed (or --dcc FILE)\n";
        return kExitBadInput;
    }
    std::optional<journal::PublicKey> trusted;
    if (a.public_key) {
        if (!a.journal) {
            err << "gyrocal verify: --public-key needs --journal PATH (the check is made here, "
                   "on the journal's file)\n";
            return kExitBadInput;
        }
        auto key = journal::load_public_key(*a.public_key);
        if (!key) {
            err << "gyrocal verify: " << key.error().message << "\n";
            return kExitFailure;
        }
        trusted = key.value();
    }
    if (const auto& path = a.journal) {
        auto journal = journal::Journal::open_read_only(*path);
        if (!journal) {
            err << "gyrocal verify: " << journal.error().describe() << "\n";
            return kExitFailure;
        }
        const auto report = journal.value().verify(session, trusted);
        if (!report) {
            err << "gyrocal verify: " << report.error().describe() << "\n";
            return kExitFailure;
        }
        out << control::printable(report.value().describe()) << "\n";
        return report.value().ok() ? kExitOk : kExitFailure;
    }
    Json body;
    if (const int code = call(options, control::VerifyRequest{session}, body, err);
        code != kExitOk) {
        return code;
    }
    if (a.json) {
        out << body.dump(2) << "\n";
    } else {
        out << control::printable(body.value("message", std::string{})) << "\n";
    }
    return body.value("intact", false) ? kExitOk : kExitFailure;
}

}  // namespace gyrocal::cli
